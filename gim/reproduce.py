"""`gim reproduce` / `make reproduce`: the whole paper at a budget, resumable, on Hydra's launchers.

1. phase 1: ``gim skills train -m seed=0..n-1 sampler=gime,random``;
2. phase 2: ``gim morl run -m`` over every registered method (the paper's four
   and the floors) x scenario x group x seed, GIM-MORL and random skills using
   the GIME library of the same seed;
3. ``gim report`` over everything.

Each stage is one Hydra multirun (``hydra/launcher=joblib`` by default: one
local process per core, one torch thread each; ``submitit_slurm`` for a
cluster).  Finished runs are skipped, so running it again continues.  Each
finished job prints one line with the overall count.
"""

from __future__ import annotations

import sys
from pathlib import Path

from omegaconf import DictConfig

from gim.config import compose
from gim.envs.scenarios import scenarios
from gim.launch import run_sweep
from gim.morl.methods import methods, registry


def finished_runs(runs_dir: str | Path, kinds: tuple[str, ...], seeds: int, marker: str) -> int:
    """Finished runs of this pipeline only: ``<runs_dir>/<...>/<kind>/seed<k>/<marker>`` for a kind it runs and
    k < seeds (other methods' or seeds' runs in the same folder do not count)."""
    root = Path(runs_dir)
    return sum(len(list(root.glob(f"**/{kind}/seed{k}/{marker}"))) for kind in kinds for k in range(seeds))


def skills_job(cfg: DictConfig) -> dict:
    from gim.skills.trainer import train_skills

    out = train_skills(cfg, progress=False)
    n = finished_runs(Path(cfg.runs_dir) / "skills", ("gime", "random"), int(cfg.budget.seeds), "metrics.json")
    total = 2 * int(cfg.budget.seeds)
    print(f"[reproduce] phase 1: {n} of {total} skill runs finished", file=sys.stderr)
    return out


def swept_methods(extensions: bool = False) -> tuple[str, ...]:
    """The methods ``gim reproduce`` runs: the paper's and the floors, and the project's extensions when asked."""
    return tuple(m for m in methods() if registry()[m].role != "extension" or extensions)


def morl_job(cfg: DictConfig) -> dict:
    from gim.morl.protocol import run_protocol

    out = run_protocol(cfg, progress=False)
    names = swept_methods(extensions=registry()[cfg.method.name].role == "extension")
    n = finished_runs(Path(cfg.runs_dir) / "morl", names, int(cfg.budget.seeds), "summary.json")
    total = len(names) * len(scenarios()) * 2 * int(cfg.budget.seeds)
    print(f"[reproduce] phase 2: {n} of {total} method runs finished", file=sys.stderr)
    return out


def reproduce(overrides: list[str], launcher: str = "joblib", extensions: bool = False) -> None:
    """Run every stage; ``overrides`` apply to all of them (e.g. budget=default); ``extensions`` adds the
    project's own methods beyond the paper (drift-aware GIM-MORL) to phase 2."""
    cfg = compose(overrides)
    n = int(cfg.budget.seeds)
    seeds = ",".join(str(s) for s in range(n))
    common = [*overrides, f"hydra/launcher={launcher}"]
    names = swept_methods(extensions)
    print(
        f"[reproduce] budget {cfg.budget.name}: {n} seeds; phase 1 = {2 * n} runs, "
        f"phase 2 = {len(names) * len(scenarios()) * 2 * n} runs ({', '.join(names)}) on {', '.join(scenarios())}",
        file=sys.stderr,
    )
    run_sweep(skills_job, [*common, f"seed={seeds}", "sampler=gime,random"], "reproduce-skills")
    library = "skills=" + "${runs_dir}/skills/gime/seed${seed}/library"
    # Hydra sweeps the first override outermost: every seed of one (scenario, group, method) comes together
    run_sweep(
        morl_job,
        [
            *common,
            f"scenario={','.join(scenarios())}",  # a partial run has whole (scenario, group) blocks
            "stationary=true,false",
            f"method={','.join(names)}",
            f"seed={seeds}",
            library,
        ],
        "reproduce-morl",
    )
