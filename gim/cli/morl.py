"""``gim morl``: run one method on one scenario, show a finished run."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from gim.cli import Every, Fps, Multirun, Overrides, Size, morl_app
from gim.errors import UserError


def _morl_job(cfg) -> dict:
    from gim.morl.protocol import run_protocol

    return run_protocol(cfg)


@morl_app.command("run")
def morl_run(overrides: Overrides = None, multirun: Multirun = False) -> None:
    """One method on one scenario: scenario=sar|ts|rg stationary=true|false method=... seed=N budget=..."""
    from gim.launch import run_single, run_sweep

    overrides = list(overrides or [])
    if multirun:
        from gim.morl.preflight import sweep_preflight

        run_sweep(_morl_job, overrides, "morl-sweep", sweep_preflight())
        return
    s = run_single(_morl_job, overrides)
    typer.echo(
        f"{s['method']} on {s['scenario']} ({s['group']}, seed {s['seed']}): "
        f"sum of median rewards {s['sum_of_median_rewards']:.2f}"
    )
    for p, m in zip(s["test_preferences"], s["median_scalarised"], strict=True):
        typer.echo(f"  P={p}  median scalarised return {m:.2f}")


@morl_app.command("show")
def morl_show(
    run_dir: Annotated[Path, typer.Argument(help="a finished run: runs/morl/<scenario>/<group>/<method>/seed<N>")],
    args: Annotated[
        list[str] | None,
        typer.Argument(
            help="preference=w1,w2 (default: the run's first test preference); skills=PATH or runs_dir=PATH "
            "when GIM-MORL's library has moved"
        ),
    ] = None,
    video: Annotated[Path | None, typer.Option("--video", help="FILE.mp4 or FILE.gif")] = None,
    every: Every = 2,
    fps: Fps = 10.0,
    size: Size = 240,
) -> None:
    """One test episode of the coverage-set member that serves a preference (chosen by the method's own test
    rule), from the start of that preference's test block (its layout and start pose; a preference outside the
    run's test preferences: the test phase's first episode); GIM-MORL's skill at each decision is printed
    and written on the frames, the vector return in the corner.  No noise, no learning."""
    import numpy as np

    from gim.morl.playback import load_run, parse_weights, show_run
    from gim.morl.preflight import check_preference

    given: dict[str, str] = {}
    for a in args or []:
        key, eq, value = a.partition("=")
        if not eq or key not in ("preference", "skills", "runs_dir"):
            raise UserError(
                f"unknown argument '{a}'; gim morl show RUN_DIR takes preference=w1,w2, skills=PATH and runs_dir=PATH"
            )
        given[key] = value
    weights = parse_weights(given.pop("preference")) if "preference" in given else None
    inches = None
    if video is not None:
        from gim.envs.video import check_every, check_size, check_video_path

        check_video_path(video)
        check_every(every)
        inches = check_size(size)
        if fps <= 0:
            raise UserError(f"--fps must be positive (got {fps:g})")
    run = load_run(run_dir, **given)
    first = np.asarray(run.test_preferences[0], dtype=np.float64)
    preference = check_preference(first if weights is None else weights, first.size, str(run.cfg.scenario.name))
    shown = show_run(run, preference, video, every, fps, inches=inches)
    from gim.envs.video import named_return

    ret = ", ".join(f"{k} {v:+.2f}" for k, v in named_return(shown.vector_return, shown.objectives))
    typer.echo(
        f"{run.cfg.method.name} {run_dir}: P={preference.tolist()} served by member {shown.member}; "
        f"protocol episode {shown.episode} (layout after {shown.layout_moves} moves), {shown.steps} steps, "
        f"return {ret}"
    )
    if shown.skills:
        from itertools import groupby

        runs = [(name, len(list(g))) for name, g in groupby(shown.skills)]
        typer.echo("  skills: " + ", ".join(f"{name} x{n}" if n > 1 else name for name, n in runs))
    if shown.video is not None:
        h, w = shown.frames[0].shape[:2]
        typer.echo(f"wrote {shown.video}: {len(shown.frames)} frames of {w} x {h}")
