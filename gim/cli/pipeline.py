"""``gim report``, ``gim reproduce``, ``gim lifelong run`` and ``gim bench``: the whole pipeline and its measures."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from gim.cli import Overrides, app, lifelong_app


@app.command("report")
def report(
    compare: Annotated[str, typer.Option("--compare", help="methods to compare with GIM-MORL")] = "ols,tlo,im-morl",
    runs: Annotated[Path | None, typer.Option("--runs", help="records folder (default: runs_dir)")] = None,
    experiment: Annotated[str | None, typer.Option("--experiment", help="read the records from MLflow")] = None,
    out: Annotated[Path | None, typer.Option("--out", help="report folder (default: <runs>/report)")] = None,
    seeds: Annotated[str | None, typer.Option("--seeds", help="expected seeds, e.g. 0-5 (default: found)")] = None,
    overrides: Overrides = None,
) -> None:
    """Statistics, figures and the HTML/Markdown report: the paper's results section for these runs."""
    from gim.evaluation.report import make_report

    _print_report(*make_report(compare, runs, experiment, out, seeds, list(overrides or [])))


@app.command("compare")
def compare(
    base: Annotated[Path, typer.Argument(help="records folder of the runs under the rules")],
    variant: Annotated[Path, typer.Argument(help="records folder of the same method's runs under a variant")],
    method: Annotated[str, typer.Option("--method", help="the method both folders ran")] = "gim_morl",
) -> None:
    """One method's runs in two records folders (the rules' and a variant's), paired by seed per scenario and
    group: both means, the exact signed-rank test (Holm over the cells), Hodges-Lehmann, A12, each side's floor
    check and normalised score."""
    from gim.evaluation.variant import compare_folders

    typer.echo("\n".join(compare_folders(base, variant, method)))


def _print_report(html: Path, mdfile: Path, result: dict, records) -> None:
    typer.echo(f"wrote {html} and {mdfile}")
    for m in result["missing"]:
        typer.echo(f"  missing: {m}")
    for path, why in records.refused:
        typer.echo(f"  refused: {path}: {why}")
    for c in result["claims"]:
        why = f"; {c['reason']}" if c["reason"] else ""
        typer.echo(f"  {c['verdict']}: {c['claim']} ({c['measured']}{why})")


@lifelong_app.command("run")
def lifelong_run_cmd(overrides: Overrides = None) -> None:
    """Skills in the static arena until the scenario's objects appear (lifelong.appear_episode), phase 2 (GIM-MORL
    with the library so far) from the drift detector's first alarm after that; writes
    runs/lifelong/<scenario>/seed<N>/lifelong.json (appearance, alarm, delay, phase 2's result)."""
    from gim.config import compose
    from gim.lifelong import lifelong_run

    overrides = list(overrides or [])
    r = lifelong_run(compose(overrides), overrides)
    if r["alarm_episode"] is None:
        typer.echo(
            f"objects appeared at episode {r['appear_episode']}; no alarm by episode {r['phase1_episodes']}: "
            "phase 2 never started"
        )
    else:
        typer.echo(
            f"objects appeared at episode {r['appear_episode']}; alarm at {r['alarm_episode']} "
            f"({r['alarm_stream']}, delay {r['delay']}); phase 2 ({r['phase2']['method']}): sum of median rewards "
            f"{r['phase2']['sum_of_median_rewards']:.2f}"
        )


@app.command("reproduce")
def reproduce_cmd(
    overrides: Overrides = None,
    launcher: Annotated[str, typer.Option("--launcher", help="Hydra launcher: joblib, submitit_local, ...")] = "joblib",
    extensions: Annotated[
        bool, typer.Option("--extensions", help="also run the project's methods beyond the paper (drift-aware)")
    ] = False,
    status: Annotated[
        bool,
        typer.Option("--status", help="say how far a reproduce at these overrides has got, and run nothing"),
    ] = False,
) -> None:
    """The whole paper: skills (GIME, random), every method x scenario x group x seed, then the report."""
    from gim.config import compose
    from gim.evaluation.report import make_report
    from gim.reproduce import format_status, reproduce
    from gim.reproduce import status as reproduce_status

    overrides = list(overrides or [])
    if status:
        typer.echo(format_status(reproduce_status(overrides, extensions)))
        return
    reproduce(overrides, launcher, extensions)
    runs_dir = [o for o in overrides if o.startswith("runs_dir=")]
    n = int(compose(overrides).budget.seeds)
    _print_report(*make_report("ols,tlo,im-morl", None, None, None, f"0-{n - 1}", runs_dir))


@app.command("bench")
def bench(
    args: Annotated[list[str] | None, typer.Argument(help="[NAME] then Hydra overrides, key=value")] = None,
) -> None:
    """Speed benchmarks as JSON: `gim bench` runs them all, `gim bench NAME key=value...` one (names:
    env, skills, update, batched, step, startup, price, sanity, morl)."""
    from gim.bench import run_benchmarks

    args = list(args or [])
    name = args.pop(0) if args and "=" not in args[0] else None
    typer.echo(json.dumps(run_benchmarks(name, args), indent=2))
