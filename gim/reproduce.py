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

import json
import os
import sys
import time
from pathlib import Path

from omegaconf import DictConfig

from gim.bench.price import run_seconds, step_costs
from gim.config import compose
from gim.envs.scenarios import scenarios
from gim.launch import run_sweep
from gim.morl.methods import methods, registry
from gim.morl.preflight import sweep_preflight


def _finish_state(done: Path, budget: str | None) -> tuple[str, str] | None:
    """A run's finish marker ``done`` as a state: None without one; ("finished", "") with one (at ``budget``
    when given: a phase-2 summary names its budget, phase 1's metrics do not), ("other", the budget it names) or
    ("unreadable", why)."""
    if not done.is_file():
        return None
    if budget is None:
        return "finished", ""
    try:
        found = json.loads(done.read_text()).get("budget")
    except (OSError, ValueError, AttributeError) as exc:
        return "unreadable", f"{done.name}: {exc}"
    return ("finished", "") if found == budget else ("other", str(found))


def finished_runs(
    runs_dir: str | Path, kinds: tuple[str, ...], seeds: int, marker: str, budget: str | None = None
) -> int:
    """Finished runs of this pipeline only: ``<runs_dir>/<...>/<kind>/seed<k>/<marker>`` for a kind it runs and
    k < seeds, and with ``budget``, a marker that names that budget (other methods', seeds' or budgets' runs in
    the same folder do not count)."""
    root = Path(runs_dir)
    return sum(
        _finish_state(p, budget) == ("finished", "")
        for kind in kinds
        for k in range(seeds)
        for p in root.glob(f"**/{kind}/seed{k}/{marker}")
    )


#: the projection a sweep's jobs read (set by :func:`reproduce`, inherited by the launcher's worker processes)
ETA_ENV = "GIM_REPRODUCE_ETA"


def _finished_seconds(
    runs_dir: Path, seeds: int, names: tuple[str, ...], secs: dict[str, float], budget: str | None
) -> float:
    """Projected seconds of the runs already finished under ``runs_dir`` (phase 2's at ``budget``)."""
    done = finished_runs(runs_dir / "skills", ("gime", "random"), seeds, "metrics.json") * secs["skills"]
    for name in names:
        done += finished_runs(runs_dir / "morl", (name,), seeds, "summary.json", budget) * secs[name]
    return done


def eta_line() -> str:
    """``; ETA HH:MM (in 1 h 20 min)`` from the projection in :data:`ETA_ENV`: the projected seconds still to
    run, at the pace of the runs finished since the start ("" without a projection or before a run finished)."""
    raw = os.environ.get(ETA_ENV)
    if not raw:
        return ""
    try:
        e = json.loads(raw)
        done = _finished_seconds(Path(e["runs_dir"]), int(e["seeds"]), tuple(e["names"]), e["secs"], e.get("budget"))
    except (OSError, ValueError, KeyError, TypeError):  # a progress line never stops a finished run's job
        return ""
    if done <= e["done_at_start"]:
        return ""
    pace = (time.time() - e["start"]) / (done - e["done_at_start"])  # wall seconds per projected core-second
    left = max(e["total"] - done, 0.0) * pace
    at = time.strftime("%H:%M", time.localtime(time.time() + left))
    return f"; ETA {at} (in {left / 3600:.1f} h)"


def skills_job(cfg: DictConfig) -> dict:
    from gim.skills.trainer import train_skills

    out = train_skills(cfg, progress=False)
    n = finished_runs(Path(cfg.runs_dir) / "skills", ("gime", "random"), int(cfg.budget.seeds), "metrics.json")
    total = 2 * int(cfg.budget.seeds)
    print(f"[reproduce] phase 1: {n} of {total} skill runs finished{eta_line()}", file=sys.stderr)
    return out


def swept_methods(extensions: bool = False) -> tuple[str, ...]:
    """The methods ``gim reproduce`` runs: the paper's, the floors and the ceiling, and the project's extensions
    when asked; never a reference method (CAPQL: the optional extra, run with ``gim morl run method=capql``)."""
    roles = {"paper", "floor", "ceiling", *(["extension"] if extensions else [])}
    return tuple(m for m in methods() if registry()[m].role in roles)


def morl_job(cfg: DictConfig) -> dict:
    from gim.morl.protocol import run_protocol

    out = run_protocol(cfg, progress=False)
    names = swept_methods(extensions=registry()[cfg.method.name].role == "extension")
    n = finished_runs(Path(cfg.runs_dir) / "morl", names, int(cfg.budget.seeds), "summary.json", str(cfg.budget.name))
    total = len(names) * len(scenarios()) * 2 * int(cfg.budget.seeds)
    print(f"[reproduce] phase 2: {n} of {total} method runs finished{eta_line()}", file=sys.stderr)
    return out


def _run_state(run_dir: Path, marker: str, key: str, offset: int, budget: str | None) -> tuple[str, str | int]:
    """One run folder as ``--status`` sees it: ("finished", ""), ("other", its budget) for a run finished at
    another budget (a phase-2 summary names its budget; phase 1's metrics do not), ("under_way", the blocks or
    cycles its checkpoint holds), ("unreadable", why), or ("none", "") for a run not begun."""
    from gim import runs
    from gim.errors import UserError

    finish = _finish_state(run_dir / marker, budget)
    if finish is not None:
        return finish
    try:
        state = runs.read_state(run_dir / "checkpoint")
        return ("under_way", int(state[key]) + offset) if key in state else ("none", "")
    except (UserError, OSError, TypeError, ValueError) as exc:
        return "unreadable", str(exc)


def status(overrides: list[str], extensions: bool = False) -> dict:
    """Where a ``gim reproduce`` at these overrides stands under its ``runs_dir``, from the run folders alone
    (nothing is run, locked or written): per phase the finished runs of its methods and seeds, the unfinished
    ones with the blocks (cycles) they have checkpointed, the phase-2 runs finished at another budget and the
    unreadable ones; per method and (scenario, group) the finished count."""
    from gim.morl.preflight import train_block_sizes
    from gim.morl.protocol import group_name

    cfg = compose(overrides)
    n, root, budget = int(cfg.budget.seeds), Path(cfg.runs_dir), str(cfg.budget.name)
    names = swept_methods(extensions)
    cells = [(sc, group_name(st)) for sc in scenarios() for st in (True, False)]
    table = {m: {f"{sc}/{g}": 0 for sc, g in cells} for m in names}
    phases = {
        "skills": [
            (f"{s} seed{k}", root / "skills" / s / f"seed{k}", None) for s in ("gime", "random") for k in range(n)
        ],
        "morl": [
            (f"{m} {sc} {g} seed{k}", root / "morl" / sc / g / m / f"seed{k}", (m, f"{sc}/{g}"))
            for m in names
            for sc, g in cells
            for k in range(n)
        ],
    }
    of = {
        "skills": int(cfg.skill_learning.cycles),
        "morl": len(train_block_sizes(cfg)) + len(cfg.protocol.test_preferences),
    }
    out = {"budget": budget, "seeds": n, "runs_dir": str(root), "exists": root.is_dir(), "table": table}
    for phase, runs_of in phases.items():
        p = out[phase] = {"finished": 0, "total": len(runs_of), "under_way": [], "other": [], "unreadable": []}
        marker, key, offset = (
            ("metrics.json", "cycle_done", 1) if phase == "skills" else ("summary.json", "blocks_done", 0)
        )
        for name, d, cell in runs_of:
            kind, detail = _run_state(d, marker, key, offset, None if phase == "skills" else budget)
            if kind == "finished":
                p["finished"] += 1
                if cell:
                    table[cell[0]][cell[1]] += 1
            elif kind == "under_way":
                p["under_way"].append({"run": name, "done": detail, "of": of[phase]})
            elif kind != "none":
                p[kind].append({"run": name, "why": detail})
    return out


def format_status(st: dict) -> str:
    """``status`` as the lines ``gim reproduce --status`` prints."""
    where = st["runs_dir"] + ("" if st["exists"] else " (no such folder: nothing has run there)")
    lines = [f"budget {st['budget']}, {st['seeds']} seeds, under {where}"]
    for phase, unit, what in (("skills", "cycle", "phase 1: skill runs"), ("morl", "block", "phase 2: method runs")):
        p = st[phase]
        lines.append(f"{what}: {p['finished']} of {p['total']} finished, {len(p['under_way'])} under way")
        lines += [f"  under way: {u['run']}, {unit} {u['done']} of {u['of']} checkpointed" for u in p["under_way"]]
        lines += [f"  finished at budget {u['why']}, not {st['budget']}: {u['run']}" for u in p["other"]]
        lines += [f"  unreadable: {u['run']}: {u['why']}" for u in p["unreadable"]]
    cols = list(next(iter(st["table"].values()))) if st["table"] else []
    width = max([len(m) for m in st["table"]] + [6])
    lines.append(f"{'method':<{width}}  " + "  ".join(f"{c:>{len(c)}}" for c in cols))
    for m, row in st["table"].items():
        counts = [f"{row[c]}/{st['seeds']}" for c in cols]
        lines.append(f"{m:<{width}}  " + "  ".join(f"{x:>{len(c)}}" for x, c in zip(counts, cols, strict=True)))
    return "\n".join(lines)


def projected_cores(launcher: str) -> int:
    """The processes the launcher runs at once here: joblib's one per core; a cluster launcher's are elsewhere
    (priced as one here)."""
    return max(os.cpu_count() or 1, 1) if launcher == "joblib" else 1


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
    secs = run_seconds(cfg, step_costs(overrides))
    total = 2 * n * secs["skills"] + sum(secs[m] for m in names) * len(scenarios()) * 2 * n
    runs_dir = Path(cfg.runs_dir)
    done = _finished_seconds(runs_dir, n, names, secs, str(cfg.budget.name))
    cores = projected_cores(launcher)
    print(
        f"[reproduce] projected on this machine: about {total / 3600:.1f} core-hours, {(total - done) / 3600:.1f} "
        f"still to run: about {(total - done) / 3600 / cores:.1f} h on {cores} cores (every episode at full "
        f"length; a TS episode ends sooner)",
        file=sys.stderr,
    )
    os.environ[ETA_ENV] = json.dumps(
        {
            "runs_dir": str(runs_dir),
            "seeds": n,
            "names": list(names),
            "budget": str(cfg.budget.name),
            "secs": secs,
            "total": total,
            "done_at_start": done,
            "start": time.time(),
        }
    )
    try:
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
            sweep_preflight(),
        )
    finally:
        os.environ.pop(ETA_ENV, None)
