"""The paper's phase-2 protocol for one method, one scenario, one group and one seed.

Training phase: the method builds its coverage set (``train_episodes``, in
blocks).  Testing phase: the ten preferences of the paper's table, in order,
``test_episodes`` each.  Run k uses seed k for the layout (and for the
method's randomness), the same for every method.  After every block the run
folder holds a checkpoint; a killed run started again continues from its last
finished block and ends with the same results.

Every method plays by the same clock: ``train_episodes`` training episodes
in the same blocks (``episodes_per_preference`` each), then the test
episodes.  The non-stationary layout of protocol episode ``e`` is a function
of ``e`` alone (``moves_before(e, every)``), so run k of every method meets
the same worlds episode by episode.  Every method also plays the same
number of episodes: OLS's and TLO's value-estimate episodes are part of
their training blocks (``kind`` ``value_estimate`` in ``episodes.csv``), so
``summary.json``'s ``env_episodes_used`` and ``control_steps_used`` (per
phase) are equal across learners up to episode lengths.

Results in the run folder: ``episodes.csv`` (every episode's phase, block,
protocol episode, layout, preference, vector and scalarised return;
bookkeeping rollouts as phase ``bookkeeping``), ``coverage_set/`` (policies
as safetensors + manifest with the region each serves), ``summary.json``.
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf

from gim import runs
from gim.envs.wrappers import scalarise
from gim.errors import UserError
from gim.morl.preflight import (  # noqa: F401  (the pre-run checks; tests reach some through this module)
    check_budget,
    preference_schedule,
    protocol_counts,
    train_block_sizes,
    validate,
)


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


def run_protocol(cfg: DictConfig, progress: bool = True) -> dict:
    """``gim morl run``: one method on one scenario and group for one seed (resumable; one writer per run
    folder: a second process on the same folder is refused with one line)."""
    from gim.ddpg import configure_torch

    runs.check_writable(cfg.runs_dir)
    device = configure_torch(cfg.compute)  # the one place a run resolves its device
    validated = validate(cfg, device)
    try:
        with runs.one_writer(run_dir_for(cfg)):
            return _run_protocol(cfg, validated, device, progress)
    except UserError:
        validated[1].close()
        raise


def _run_protocol(cfg: DictConfig, validated, device: str, progress: bool) -> dict:
    import mlflow
    from tqdm.auto import tqdm

    from gim.errors import check_interrupted
    from gim.tracking import mlflow_run, resumable_at

    cls, env, library = validated
    out = run_dir_for(cfg)
    h = _hash_of_run(cfg, library)
    ckpt = out / "checkpoint"
    if (out / "summary.json").is_file() and runs.read_state(ckpt).get("config_hash") == h:
        env.close()
        print(f"{out}: already finished", file=sys.stderr)
        return json.loads((out / "summary.json").read_text())
    method = cls(cfg, env, int(cfg.seed), library, device=device)
    prefs = preference_schedule(cfg, method.n_objectives)
    sizes = train_block_sizes(cfg)
    n_train = len(sizes)
    state = runs.read_state(ckpt)
    runs.check_same_config(state, h, out)
    rows: list[dict] = state.get("rows", [])
    done = int(state.get("blocks_done", 0))
    if done:
        method.load(ckpt / state["method_dir"])
        method.recorder.episode = int(state["protocol_episode"])
        method.recorder.bookkeeping_episodes = int(state["bookkeeping_episodes"])
        print(f"resuming {out} after block {done}", file=sys.stderr)
    total = n_train + len(prefs)
    name = f"morl-{cfg.method.name}-{cfg.scenario.name}-{group_name(bool(cfg.stationary))}-seed{int(cfg.seed)}"
    try:
        with (
            resumable_at(out, lambda: runs.read_state(ckpt).get("blocks_done", 0), "block"),
            mlflow_run(cfg, name, state.get("mlflow_run_id"), tags={"phase": "morl"}) as run,
        ):
            with tqdm(total=total, initial=done, desc=name, unit="block", disable=not progress, file=sys.stderr) as bar:
                for b in range(done, total):
                    check_interrupted()  # a signal swallowed in a finalizer during the last block
                    if b < n_train:
                        phase, block, episodes = "train", b, sizes[b]
                        if method.learns:
                            pref, records = method.train_block(block, episodes)
                        else:  # a floor learns nothing: its clock advances, its training phase is not played
                            pref, records = np.full(method.n_objectives, 1.0 / method.n_objectives), []
                            method.recorder.skip(episodes)
                    else:
                        phase, block = "test", b - n_train
                        pref, episodes = prefs[block], int(cfg.protocol.test_episodes)
                        records = method.test_block(pref, episodes, block)
                    if method.learns or phase == "test":
                        _check_block(cfg.method.name, phase, block, records, episodes)
                    new = [_row(phase, block, pref, r) for r in records]
                    new += [_row("bookkeeping", block, pref, r) for r in method.recorder.pop_bookkeeping()]
                    rows.extend(new)
                    scal = [r["scalarised"] for r in new if r["phase"] == phase]
                    if scal:
                        median = float(np.median(scal))
                        mlflow.log_metrics(
                            {f"{phase}/median_scalarised": median, f"{phase}/w1": float(pref[0])}, step=b
                        )
                    method_dir = f"method.b{b + 1}"  # a new folder per block: a kill never leaves a mixed one
                    method.save(ckpt / method_dir)
                    runs.write_state(
                        ckpt,
                        {
                            "blocks_done": b + 1,
                            "method_dir": method_dir,
                            "rows": rows,
                            "protocol_episode": int(method.recorder.episode),
                            "bookkeeping_episodes": int(method.recorder.bookkeeping_episodes),
                            "mlflow_run_id": run.info.run_id,
                            "config_hash": h,
                        },
                    )
                    for old in ckpt.glob("method.b*"):
                        if old.name != method_dir:
                            shutil.rmtree(old)
                    progress = f"median {np.median(scal):.2f}" if scal else "no training (floor)"
                    bar.set_postfix_str(f"{phase} w1={pref[0]:.2f} {progress}")
                    bar.update(1)
            check_interrupted()  # a signal swallowed during the last block: the rerun only finishes
            summary = _finish(cfg, out, rows, method, prefs, run.info.run_id)
            mlflow.log_metrics(
                {
                    "sum_of_median_rewards": summary["sum_of_median_rewards"],
                    "train_episodes_used": summary["train_episodes_used"],
                    "bookkeeping_episodes": summary["bookkeeping_episodes"],
                    **{f"control_steps/{k}": float(v) for k, v in summary["control_steps_used"].items()},
                    **{f"front/{k}": float(v) for k, v in summary["front_metrics"].items()},
                    **{k: float(v) for k, v in summary["method_metrics"].items() if np.isfinite(v)},
                }
            )
            mlflow.log_artifact(str(out / "episodes.csv"))
            mlflow.log_artifact(str(out / "front.csv"))
            mlflow.log_dict(summary, "summary.json")
            mlflow.log_artifacts(str(out / "coverage_set"), artifact_path="coverage_set")
        # the file that marks the run finished, written last and atomically: a kill before it leaves a run whose
        # checkpoint holds every block, and the next start only writes the records again
        runs.write_json_atomic(out / "summary.json", summary)
    finally:
        method.close()
    return summary


def _check_block(method: str, phase: str, block: int, records: list, episodes: int) -> None:
    """Every method spends exactly the protocol's episodes (a method that does not is a bug, not bad input)."""
    if len(records) != episodes:
        raise RuntimeError(f"{method} returned {len(records)} episodes for {phase} block {block}; expected {episodes}")


def _hash_of_run(cfg: DictConfig, library=None) -> str:
    """The run's config hash; a run that reads a skill library also hashes the library's weights (a library
    retrained in place, under other skill rewards say, does not pass for the one the run read)."""
    keys = ("seed", "stationary", "scenario", "method", "protocol", "env", "compute")
    extra = {} if library is None else {"library_weights": str(library.manifest["weights"]["sha256"])}
    # an atomic learner acting by its actor (the paper's DDPG, the default) hashes as before the option existed,
    # so its finished runs and their records stay recognised across commits
    acting = cfg.method.get("acting", "actor")
    drop = (
        ("method.acting",)
        if "skill_steps" not in cfg.method and str(getattr(acting, "value", acting)) == "actor"
        else ()
    )
    return runs.config_hash(cfg, keys, drop=drop, skills=str(cfg.skills), **extra)


def _row(phase: str, block: int, pref: np.ndarray, rec) -> dict:
    row = {"phase": phase, "block": block, "episode": int(rec.episode)}
    row.update({"layout": int(rec.layout_moves), "layout_hash": rec.layout_hash})
    row.update({f"w{i + 1}": float(w) for i, w in enumerate(pref)})
    row.update({f"return{i + 1}": float(v) for i, v in enumerate(rec.vector_return)})
    row["scalarised"] = scalarise(rec.vector_return, pref)
    row["length"] = int(rec.length)
    row["kind"] = rec.kind
    return row


def interaction_used(df) -> tuple[dict[str, int], dict[str, int]]:
    """Episodes and control steps played with the world, per phase (train, bookkeeping, test)."""
    episodes, steps = {}, {}
    for phase in ("train", "bookkeeping", "test"):
        part = df[df.phase == phase] if len(df) else df
        episodes[phase] = int(len(part))
        steps[phase] = int(part["length"].sum()) if len(part) else 0
    return episodes, steps


def _finish(cfg: DictConfig, out: Path, rows: list[dict], method, prefs, mlflow_run_id: str) -> dict:
    import pandas as pd

    from gim.checkpoint import save_policies
    from gim.metrics import front_metrics, sum_of_median_rewards
    from gim.morl.rules import rules_of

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
    method.write_records(out)
    members = method.coverage_set()
    save_policies(cs_dir, {m.name: m.params for m in members})
    (cs_dir / "manifest.json").write_text(
        json.dumps(
            {
                "method": cfg.method.name,
                "scenario": cfg.scenario.name,
                "members": [m.manifest() for m in members],
            },
            indent=2,
        )
    )
    episodes_used, steps_used = interaction_used(df)
    front = front_metrics(np.asarray(means), np.asarray(prefs), np.asarray(cfg.scenario.hv_reference, dtype=float))
    pd.DataFrame(
        [
            {
                "preference": i,
                **{f"w{j + 1}": float(w) for j, w in enumerate(p)},
                **{f"return{j + 1}": v for j, v in enumerate(m)},
            }
            for i, (p, m) in enumerate(zip(prefs, means, strict=True))
        ]
    ).to_csv(out / "front.csv", index=False)
    summary = {
        "method": cfg.method.name,
        "scenario": cfg.scenario.name,
        "group": group_name(bool(cfg.stationary)),
        "seed": int(cfg.seed),
        "budget": cfg.budget.name,
        "protocol": protocol_counts(cfg),
        "test_preferences": [p.tolist() for p in prefs],
        "median_scalarised": medians,
        "mean_vector_returns": means,
        "sum_of_median_rewards": sum_of_median_rewards(medians),
        "train_episodes_used": int((df.phase == "train").sum()),
        "bookkeeping_episodes": int((df.phase == "bookkeeping").sum()),
        "env_episodes_used": episodes_used,
        "control_steps_used": steps_used,
        "rules": rules_of(cfg),
        "front_metrics": front,
        "method_metrics": method.run_metrics(),
        "mlflow_run_id": mlflow_run_id,
    }
    (out / "config.yaml").write_text(OmegaConf.to_yaml(cfg))
    return summary


__all__ = ["run_protocol", "preference_schedule", "validate"]
