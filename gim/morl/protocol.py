"""The paper's phase-2 protocol for one method, one scenario, one group and one seed.

Training phase: the method builds its coverage set (``train_episodes``, in
blocks).  Testing phase: the ten preferences of the paper's table, in order,
``test_episodes`` each.  Run k uses seed k for the layout (and for the
method's randomness), the same for every method.  After every block the run
folder holds a checkpoint; a killed run started again continues from its last
finished block and ends with the same results.

Results in the run folder: ``episodes.csv`` (every episode's phase, block,
preference, vector and scalarised return), ``coverage_set/`` (policies as
safetensors + manifest with the region each serves), ``summary.json``.
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf

from gim.errors import UserError

STATE = "state.json"


def group_name(stationary: bool) -> str:
    return "stationary" if stationary else "nonstationary"


def run_dir_for(cfg: DictConfig) -> Path:
    return (
        Path(cfg.runs_dir)
        / "morl"
        / cfg.scenario.name
        / group_name(bool(cfg.stationary))
        / cfg.method.name
        / f"seed{int(cfg.seed)}"
    )


def preference_schedule(cfg: DictConfig, n_objectives: int) -> list[np.ndarray]:
    """The test phase's preferences in order, validated (UserError, one line)."""
    prefs = [np.asarray(p, dtype=np.float64) for p in cfg.protocol.test_preferences]
    if not prefs:
        raise UserError("protocol.test_preferences is empty; give a list like [[0.66,0.34],[0.33,0.67]]")
    for i, p in enumerate(prefs):
        if p.shape != (n_objectives,):
            raise UserError(
                f"test preference {i + 1} {p.tolist()} has {p.size} weights; scenario "
                f"'{cfg.scenario.name}' has {n_objectives} objectives"
            )
        if (p < 0).any() or abs(p.sum() - 1.0) > 1e-6:
            raise UserError(
                f"test preference {i + 1} {p.tolist()} must be non-negative and sum to 1 (sums to {p.sum():g})"
            )
    return prefs


def newest_library(runs_dir: str | Path) -> Path | None:
    """The most recently written skill library under ``runs_dir/skills``."""
    libs = sorted(Path(runs_dir).glob("skills/*/*/library/manifest.json"), key=lambda p: p.stat().st_mtime)
    return libs[-1].parent if libs else None


def resolve_library(cfg: DictConfig):
    """The skill library GIM-MORL uses: ``skills=PATH`` or the newest one (says which)."""
    from gim.skills.library import SkillLibrary

    path = cfg.skills
    if path is None:
        path = newest_library(cfg.runs_dir)
        if path is None:
            raise UserError(
                f"no skill library under {cfg.runs_dir}/skills; make one with 'gim skills train' or pass skills=PATH"
            )
        print(f"using the newest skill library: {path}", file=sys.stderr)
    return SkillLibrary.load(path)


def validate(cfg: DictConfig):
    """Everything that can be checked before a run folder is made; returns (env, library)."""
    from gim.envs import make_env
    from gim.morl.methods import method_class

    cls = method_class(cfg.method.name)
    p = cfg.protocol
    for key in ("train_episodes", "test_episodes", "episodes_per_preference"):
        if int(p[key]) < 1:
            raise UserError(f"protocol.{key} must be at least 1 (got {p[key]})")
    env = make_env(cfg)
    try:
        preference_schedule(cfg, env.unwrapped.reward_space.shape[0])
        library = None
        if cls.uses_skills:
            library = resolve_library(cfg)
            library.check_spaces(env.observation_space, env.action_space)
    except Exception:
        env.close()
        raise
    return cls, env, library


def run_protocol(cfg: DictConfig, progress: bool = True) -> dict:
    """``gim morl run``: one method on one scenario and group for one seed (resumable)."""
    import mlflow
    import torch
    from tqdm.auto import tqdm

    from gim.tracking import mlflow_run

    torch.set_num_threads(1)
    cls, env, library = validate(cfg)
    out = run_dir_for(cfg)
    h = _hash_of_run(cfg)
    ckpt = out / "checkpoint"
    if (out / "summary.json").is_file() and _read_state(ckpt).get("config_hash") == h:
        env.close()
        print(f"{out}: already finished", file=sys.stderr)
        return json.loads((out / "summary.json").read_text())
    method = cls(cfg, env, int(cfg.seed), library)
    prefs = preference_schedule(cfg, method.n_objectives)
    n_train = method.n_train_blocks()
    state = _read_state(ckpt)
    if state and state.get("config_hash") != h:
        raise UserError(f"{out} holds a run with a different config; delete it or set another runs_dir")
    rows: list[dict] = state.get("rows", [])
    done = int(state.get("blocks_done", 0))
    if done:
        method.load(ckpt / state["method_dir"])
        env.unwrapped.episode_index = int(state["episode_index"])
        print(f"resuming {out} after block {done}", file=sys.stderr)
    total = n_train + len(prefs)
    name = f"morl-{cfg.method.name}-{cfg.scenario.name}-{group_name(bool(cfg.stationary))}-seed{int(cfg.seed)}"
    try:
        with mlflow_run(cfg, name, state.get("mlflow_run_id"), tags={"phase": "morl"}) as run:
            bar = tqdm(total=total, initial=done, desc=name, unit="block", disable=not progress, file=sys.stderr)
            for b in range(done, total):
                if b < n_train:
                    phase, block = "train", b
                    pref, records = method.train_block(block)
                else:
                    phase, block = "test", b - n_train
                    pref = prefs[block]
                    records = method.test_block(pref, int(cfg.protocol.test_episodes), block)
                new = [_row(phase, block, pref, r) for r in records]
                rows.extend(new)
                scal = [r["scalarised"] for r in new]
                median = float(np.median(scal)) if scal else 0.0
                mlflow.log_metrics({f"{phase}/median_scalarised": median, f"{phase}/w1": float(pref[0])}, step=b)
                method_dir = f"method.b{b + 1}"  # a new folder per block: a kill never leaves a mixed one
                method.save(ckpt / method_dir)
                _write_state(
                    ckpt,
                    {
                        "blocks_done": b + 1,
                        "method_dir": method_dir,
                        "rows": rows,
                        "episode_index": int(env.unwrapped.episode_index),
                        "mlflow_run_id": run.info.run_id,
                        "config_hash": h,
                    },
                )
                for old in ckpt.glob("method.b*"):
                    if old.name != method_dir:
                        shutil.rmtree(old)
                bar.set_postfix_str(f"{phase} w1={pref[0]:.2f} median {np.median(scal) if scal else 0:.2f}")
                bar.update(1)
            bar.close()
            summary = _finish(cfg, out, rows, method, prefs)
            mlflow.log_metrics({"sum_of_median_rewards": summary["sum_of_median_rewards"]})
            mlflow.log_artifact(str(out / "episodes.csv"))
            mlflow.log_artifact(str(out / "summary.json"))
            mlflow.log_artifacts(str(out / "coverage_set"), artifact_path="coverage_set")
    finally:
        method.close()
    return summary


def _hash_of_run(cfg: DictConfig) -> str:
    import hashlib

    full = OmegaConf.to_container(cfg, resolve=True)  # resolved against the root (${budget.*} interpolations)
    keys = {k: full[k] for k in ("seed", "stationary", "scenario", "method", "protocol", "env")}
    keys["skills"] = str(cfg.skills)
    text = json.dumps(keys, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _read_state(ckpt: Path) -> dict:
    path = ckpt / STATE
    if not path.is_file():
        return {}
    try:
        return json.loads(path.read_text())
    except ValueError as exc:
        raise UserError(f"unreadable checkpoint {path}: {exc}; delete {ckpt.parent} to start over") from exc


def _write_state(ckpt: Path, state: dict) -> None:
    tmp = ckpt / (STATE + ".tmp")
    tmp.write_text(json.dumps(state))
    tmp.replace(ckpt / STATE)


def _row(phase: str, block: int, pref: np.ndarray, rec) -> dict:
    row = {"phase": phase, "block": block}
    row.update({f"w{i + 1}": float(w) for i, w in enumerate(pref)})
    row.update({f"return{i + 1}": float(v) for i, v in enumerate(rec.vector_return)})
    row["scalarised"] = float(np.dot(pref, rec.vector_return))
    row["length"] = int(rec.length)
    return row


def _finish(cfg: DictConfig, out: Path, rows: list[dict], method, prefs) -> dict:
    import pandas as pd
    from safetensors.torch import save_file

    from gim.evaluation.metrics import sum_of_median_rewards

    df = pd.DataFrame(rows)
    df.to_csv(out / "episodes.csv", index=False)
    test = df[df.phase == "test"]
    medians = [float(test[test.block == i].scalarised.median()) for i in range(len(prefs))]
    n = method.n_objectives
    means = [[float(test[test.block == i][f"return{j + 1}"].mean()) for j in range(n)] for i in range(len(prefs))]
    cs_dir = out / "coverage_set"
    if cs_dir.exists():
        shutil.rmtree(cs_dir)
    cs_dir.mkdir(parents=True)
    members = method.coverage_set()
    tensors = {f"{m['name']}/{k}": v.contiguous() for m in members for k, v in m["params"].items()}
    if tensors:
        save_file(tensors, str(cs_dir / "policies.safetensors"))
    (cs_dir / "manifest.json").write_text(
        json.dumps(
            {
                "method": cfg.method.name,
                "scenario": cfg.scenario.name,
                "members": [{"name": m["name"], **m["meta"]} for m in members],
            },
            indent=2,
        )
    )
    summary = {
        "method": cfg.method.name,
        "scenario": cfg.scenario.name,
        "group": group_name(bool(cfg.stationary)),
        "seed": int(cfg.seed),
        "budget": cfg.budget.name,
        "test_preferences": [p.tolist() for p in prefs],
        "median_scalarised": medians,
        "mean_vector_returns": means,
        "sum_of_median_rewards": sum_of_median_rewards(medians),
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    (out / "config.yaml").write_text(OmegaConf.to_yaml(cfg))
    return summary


__all__ = ["run_protocol", "preference_schedule", "validate"]
