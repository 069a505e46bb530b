"""Checkpoints that load without unpickling anything: tensors in safetensors, the rest in JSON, buffers in npz.

A run folder copied from a colleague or a cluster must not be able to run
code when it is resumed.  SB3's ``save()`` zips pickled objects and its
replay-buffer files are pickles, and ``torch.save`` of a state dict is a
pickle; here a state (nested dicts, lists, numbers, strings, numpy RNG
states, torch tensors) is written as ``<stem>.safetensors`` (every tensor)
plus ``<stem>.json`` (everything else, with a reference per tensor), and an
SB3 off-policy model as its policy's and optimisers' states, its counters and
its replay buffer's arrays (``np.load(allow_pickle=False)``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

_TENSOR, _INTKEYS, _ARRAY = "__tensor__", "__intkeys__", "__ndarray__"
BUFFER_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts", "vector_rewards")


def _file(stem: Path, ext: str) -> Path:
    """``stem`` + ``ext`` (stems such as ``skill3.c12`` hold dots of their own)."""
    return stem.parent / (stem.name + ext)


def _encode(obj: Any, tensors: dict, path: str) -> Any:
    import torch

    if isinstance(obj, torch.Tensor):
        tensors[path] = obj.detach().cpu().contiguous()
        return {_TENSOR: path}
    if isinstance(obj, np.ndarray):
        return {_ARRAY: obj.tolist(), "dtype": str(obj.dtype)}
    if isinstance(obj, dict):
        if obj and all(isinstance(k, int) for k in obj):
            return {_INTKEYS: {str(k): _encode(v, tensors, f"{path}/{k}") for k, v in obj.items()}}
        return {str(k): _encode(v, tensors, f"{path}/{k}") for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_encode(v, tensors, f"{path}/{i}") for i, v in enumerate(obj)]
    if isinstance(obj, np.generic):
        return obj.item()
    return obj


def _decode(obj: Any, tensors: dict) -> Any:
    if isinstance(obj, dict):
        if _TENSOR in obj:
            return tensors[obj[_TENSOR]]
        if _ARRAY in obj:
            return np.asarray(obj[_ARRAY], dtype=obj["dtype"])
        if _INTKEYS in obj:
            return {int(k): _decode(v, tensors) for k, v in obj[_INTKEYS].items()}
        return {k: _decode(v, tensors) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_decode(v, tensors) for v in obj]
    return obj


def save_state(stem: Path, state: Any) -> None:
    """``stem.json`` + ``stem.safetensors`` (when there are tensors)."""
    from safetensors.torch import save_file

    tensors: dict = {}
    data = _encode(state, tensors, "s")
    if tensors:
        save_file(tensors, str(_file(stem, ".safetensors")))
    _file(stem, ".json").write_text(json.dumps(data))


def load_state(stem: Path) -> Any:
    from safetensors.torch import load_file

    f = _file(stem, ".safetensors")
    tensors = load_file(str(f)) if f.is_file() else {}
    return _decode(json.loads(_file(stem, ".json").read_text()), tensors)


POLICIES = "policies.safetensors"


def save_policies(folder: Path, policies: dict[str, dict[str, Any]]) -> None:
    """Named parameter sets in one ``policies.safetensors`` under ``folder``, keyed ``<name>/<key>`` (none: no
    file).  The one format of every method's policies and of a run's coverage set."""
    from safetensors.torch import save_file

    tensors = {f"{name}/{k}": v.contiguous() for name, params in policies.items() for k, v in params.items()}
    if tensors:
        save_file(tensors, str(Path(folder) / POLICIES))


def load_policies(folder: Path) -> dict[str, dict[str, Any]]:
    """:func:`save_policies`' sets back, by name (an empty dict when the folder holds no file)."""
    from safetensors.torch import load_file

    f = Path(folder) / POLICIES
    out: dict[str, dict[str, Any]] = {}
    for key, v in (load_file(str(f)) if f.is_file() else {}).items():
        name, _, k = key.partition("/")
        out.setdefault(name, {})[k] = v
    return out


def save_replay(buffer, path: Path) -> None:
    """A replay buffer's filled rows, position and fullness as ``.npz`` (no pickle)."""
    n = buffer.size()
    arrays = {k: getattr(buffer, k)[:n] for k in BUFFER_ARRAYS if hasattr(buffer, k)}
    np.savez(path, pos=buffer.pos, full=buffer.full, **arrays)


def load_replay(buffer, path: Path) -> None:
    with np.load(path, allow_pickle=False) as z:
        for k in BUFFER_ARRAYS:
            if k in z.files:
                a = z[k]
                getattr(buffer, k)[: len(a)] = a
        buffer.pos, buffer.full = int(z["pos"]), bool(z["full"])


_COUNTERS = ("num_timesteps", "_n_updates", "_episode_num", "_current_progress_remaining")


def save_model(model, stem: Path) -> None:
    """An SB3 off-policy model's learning state: policy and optimisers (safetensors + JSON), counters, buffer."""
    state = {
        "policy": model.policy.state_dict(),
        "actor_optimizer": model.actor.optimizer.state_dict(),
        "critic_optimizer": model.critic.optimizer.state_dict(),
        "counters": {k: getattr(model, k) for k in _COUNTERS},
    }
    save_state(stem, state)
    save_replay(model.replay_buffer, _file(stem, ".buffer.npz"))


def load_model(model, stem: Path) -> None:
    """Restore what :func:`save_model` wrote into a model built with the same config."""
    state = load_state(stem)
    model.policy.load_state_dict(state["policy"])
    model.actor.optimizer.load_state_dict(state["actor_optimizer"])
    model.critic.optimizer.load_state_dict(state["critic_optimizer"])
    for k, v in state["counters"].items():
        setattr(model, k, v)
    load_replay(model.replay_buffer, _file(stem, ".buffer.npz"))


def model_files(stem: str) -> set[str]:
    """The file names :func:`save_model` writes for ``stem``."""
    return {f"{stem}.json", f"{stem}.safetensors", f"{stem}.buffer.npz"}
