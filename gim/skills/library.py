"""The skill library: each skill's actor weights in safetensors plus a JSON manifest.

Loading never unpickles: the weights are a safetensors file and the network
is rebuilt from the manifest's shapes.  A library whose observation or action
space does not match the env it is used in is refused.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from gim import __version__
from gim.errors import UserError
from gim.skills.rewards import SKILL_REWARDS_VERSION

MANIFEST = "manifest.json"
WEIGHTS = "skills.safetensors"
FORMAT = "gim-skill-library/1"


def actor_network(obs_dim: int, act_dim: int, net_arch: list[int]) -> nn.Sequential:
    """The DDPG actor: Linear-ReLU per hidden layer, then Linear-Tanh: SB3's ``actor.mu``, built by SB3's own
    ``create_mlp`` (the same layers and state-dict keys)."""
    from stable_baselines3.common.torch_layers import create_mlp

    return nn.Sequential(*create_mlp(obs_dim, act_dim, list(net_arch), nn.ReLU, squash_output=True))


def skills_checksum(names: list[str]) -> str:
    """The manifest's checksum of its skill list (order included): a hand-edited list no longer matches."""
    import hashlib

    return hashlib.sha256("\n".join(names).encode()).hexdigest()


def check_skill_list(folder: Path, names: list[str], stored: set[str]) -> None:
    """A library holds the paper's skill table, each skill once, and its weights hold exactly those skills
    (UserError, one line)."""
    from gim.skills.rewards import SKILL_NAMES

    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise UserError(f"skill library {folder} lists {', '.join(repeated)} more than once")
    unknown = [n for n in names if n not in SKILL_NAMES]
    if unknown:
        raise UserError(
            f"skill library {folder} lists unknown skills {', '.join(unknown)}; valid: {', '.join(SKILL_NAMES)}"
        )
    missing = [n for n in SKILL_NAMES if n not in names]
    if missing:
        raise UserError(f"skill library {folder} lacks {', '.join(missing)} of the skill table (it lists {len(names)})")
    extra = sorted(stored - set(names))
    if extra:
        raise UserError(
            f"skill library {folder}: its weights hold skills its manifest does not list ({', '.join(extra)})"
        )


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@dataclass
class SkillLibrary:
    """The frozen actors of the generic skills, in the paper's table order."""

    names: list[str]
    actors: dict[str, nn.Sequential]
    obs_dim: int
    act_dim: int
    net_arch: list[int]
    manifest: dict[str, Any]
    device: str = "cpu"

    def to(self, device: str) -> SkillLibrary:
        """The actors on ``device`` (``compute.device``: every learner and the library on one device)."""
        for net in self.actors.values():
            net.to(device)
        self.device = str(device)
        return self

    def weights_digest(self) -> str:
        """SHA-256 of the skill names and actor weights as they are in memory (a library changed after loading
        has another digest; the file's checksum in ``manifest.json`` speaks of the file only)."""
        h = hashlib.sha256()
        for name in self.names:
            for key, t in self.actors[name].state_dict().items():
                h.update(f"{name}.{key}:{tuple(t.shape)}".encode())
                h.update(t.detach().cpu().contiguous().numpy().tobytes())
        return h.hexdigest()

    def act(self, skill: int | str, obs: np.ndarray) -> np.ndarray:
        """The skill's deterministic action for one observation."""
        name = self.names[skill] if isinstance(skill, int) else skill
        with torch.no_grad():
            x = torch.as_tensor(obs, dtype=torch.float32, device=self.device).reshape(1, -1)
            out = self.actors[name](x)
        return out.cpu().numpy()[0]

    def check_spaces(self, observation_space, action_space) -> None:
        """Refuse an env whose spaces differ from the library's (UserError)."""
        obs = int(np.prod(observation_space.shape))
        act = int(np.prod(action_space.shape))
        if obs != self.obs_dim or act != self.act_dim:
            raise UserError(
                f"skill library spaces (observation {self.obs_dim}, action {self.act_dim}) do not match "
                f"the env (observation {obs}, action {act}); train a library with the same env.camera settings"
            )

    # -- files ----------------------------------------------------------
    @staticmethod
    def save(
        folder: Path,
        actors: dict[str, nn.Module],
        obs_space,
        act_space,
        net_arch: list[int],
        config: dict,
        metrics: dict,
    ) -> Path:
        """Write ``manifest.json`` and ``skills.safetensors`` into ``folder``."""
        from safetensors.torch import save_file

        folder.mkdir(parents=True, exist_ok=True)
        tensors = {}
        for name, net in actors.items():
            for key, t in net.state_dict().items():
                tensors[f"{name}.{key}"] = t.detach().cpu().contiguous()
        weights = folder / WEIGHTS
        save_file(tensors, str(weights))
        manifest = {
            "format": FORMAT,
            "package_version": __version__,
            "skills": list(actors),
            "observation_space": {
                "shape": list(obs_space.shape),
                "low": float(np.min(obs_space.low)),
                "high": float(np.max(obs_space.high)),
            },
            "action_space": {
                "shape": list(act_space.shape),
                "low": float(np.min(act_space.low)),
                "high": float(np.max(act_space.high)),
            },
            "network": {"kind": "ddpg-actor", "net_arch": list(net_arch), "activation": "relu", "output": "tanh"},
            "weights": {"file": WEIGHTS, "sha256": _sha256(weights)},
            "skills_sha256": skills_checksum(list(actors)),
            "skill_rewards_version": SKILL_REWARDS_VERSION,
            "config": config,
            "metrics": metrics,
        }
        tmp = folder / (MANIFEST + ".tmp")
        tmp.write_text(json.dumps(manifest, indent=2))
        tmp.replace(folder / MANIFEST)
        return folder

    @classmethod
    def load(cls, folder: str | Path) -> SkillLibrary:
        """Read a library; UserError with one line if it is missing or corrupt."""
        from safetensors import SafetensorError
        from safetensors.torch import load_file

        given = Path(folder)
        mpath = given / MANIFEST if given.is_dir() or given.suffix != ".json" else given
        folder = mpath.parent
        if not mpath.is_file():
            raise UserError(f"no skill library at {given} (missing {MANIFEST}); make one with 'gim skills train'")
        try:
            manifest = json.loads(mpath.read_text())
            names = list(manifest["skills"])
            obs_dim = int(np.prod(manifest["observation_space"]["shape"]))
            act_dim = int(np.prod(manifest["action_space"]["shape"]))
            arch = [int(w) for w in manifest["network"]["net_arch"]]
            wfile = folder / manifest["weights"]["file"]
            expected = manifest["weights"]["sha256"]
        except (ValueError, KeyError, TypeError) as exc:
            raise UserError(f"corrupt skill library manifest {mpath}: {exc}") from exc
        if manifest.get("format") != FORMAT:
            raise UserError(f"{mpath} is not a gim skill library (format {manifest.get('format')!r})")
        if not wfile.is_file():
            raise UserError(f"skill library {folder} lacks its weights file {wfile.name}")
        if _sha256(wfile) != expected:
            raise UserError(f"corrupt skill library {folder}: {wfile.name} does not match its checksum")
        if "skills_sha256" in manifest and manifest["skills_sha256"] != skills_checksum(names):
            raise UserError(f"corrupt skill library {folder}: its skill list does not match its checksum")
        try:
            tensors = load_file(str(wfile))
        except (SafetensorError, OSError, ValueError) as exc:
            raise UserError(f"corrupt skill library weights {wfile}: {exc}") from exc
        check_skill_list(folder, names, {k.split(".", 1)[0] for k in tensors})
        actors = {}
        for name in names:
            net = actor_network(obs_dim, act_dim, arch)
            state = {k[len(name) + 1 :]: v for k, v in tensors.items() if k.startswith(name + ".")}
            try:
                net.load_state_dict(state)
            except RuntimeError as exc:
                raise UserError(f"corrupt skill library {folder}: weights of {name!r} do not fit") from exc
            net.eval()
            actors[name] = net
        return cls(names, actors, obs_dim, act_dim, arch, manifest)
