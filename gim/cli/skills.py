"""``gim skills``: train the ten skills, check their behaviour, show a library."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from gim.cli import Every, Fps, Multirun, Overrides, Size, skills_app
from gim.errors import UserError


def _train_job(cfg) -> dict:
    from gim.skills.trainer import train_skills

    return train_skills(cfg)


@skills_app.command("train")
def skills_train(overrides: Overrides = None, multirun: Multirun = False) -> None:
    """Train the ten generic skills with a sampler: sampler=gime|random seed=N budget=..."""
    from gim.launch import run_single, run_sweep

    overrides = list(overrides or [])
    if multirun:
        run_sweep(_train_job, overrides, "skills-sweep")
        return
    summary = run_single(_train_job, overrides)
    typer.echo(_format_skill_table(summary))


def _format_skill_table(summary: dict) -> str:
    lines = [f"{'skill':18s} {'success':>8s} {'explored':>9s}"]
    for name, s in summary["success"].items():
        lines.append(f"{name:18s} {s:8.2f} {summary['exploration'][name]:9.2f}")
    return "\n".join(lines)


@skills_app.command("check")
def skills_check(
    path: Path,
    overrides: Overrides = None,
    poses: Annotated[int, typer.Option("--poses", help="start poses per skill (at least 12)")] = 12,
    steps: Annotated[int, typer.Option("--steps", help="control steps per start pose")] = 20,
) -> None:
    """Measure what each skill of a library does (forward and yaw speed, rpm, heading change, distance to the
    nearest obstacle) from seeded start poses, and print pass or fail per skill (README: "The skills")."""
    from gim.config import compose, to_object
    from gim.skills.check import check_library, format_check
    from gim.skills.library import SkillLibrary

    if poses < 12:
        raise UserError(f"--poses must be at least 12 (got {poses})")
    if steps < 1:
        raise UserError(f"--steps must be at least 1 (got {steps})")
    lib = SkillLibrary.load(path)
    cfg = compose(list(overrides or []))
    check = check_library(lib, to_object(cfg.env), float(cfg.skill_learning.tau), poses, steps)
    typer.echo(format_check(check))


@skills_app.command("show")
def skills_show(
    path: Path,
    overrides: Overrides = None,
    video: Annotated[
        Path | None, typer.Option("--video", help="folder for one clip per skill, <skill>.mp4 (or .gif)")
    ] = None,
    fmt: Annotated[str, typer.Option("--format", help="mp4 or gif (with --video)")] = "mp4",
    steps: Annotated[int, typer.Option("--steps", help="control steps per skill clip")] = 40,
    every: Every = 2,
    fps: Fps = 10.0,
    size: Size = 240,
) -> None:
    """Print a skill library's manifest; with overrides, check it fits the env they describe.

    With --video DIR, a short clip of every skill in the static arena (bounce back and turn around start
    facing an obstacle, as in training), the skill's reward so far in the corner.
    """
    from gim.skills.library import SkillLibrary

    if video is not None:
        from gim.envs.video import check_every, check_size
        from gim.runs import check_writable

        if fmt not in ("mp4", "gif"):
            raise UserError(f"--format must be mp4 or gif (got '{fmt}')")
        if steps < 1:
            raise UserError(f"--steps must be at least 1 (got {steps})")
        check_every(every)
        inches = check_size(size)
        check_writable(video, "--video")
    lib = SkillLibrary.load(path)
    if overrides or video is not None:
        from gim.config import compose
        from gim.envs import make_env

        cfg = compose(list(overrides or []))
        env = make_env(cfg)
        try:
            lib.check_spaces(env.observation_space, env.action_space)
        finally:
            env.close()
    m = lib.manifest
    typer.echo(f"skill library {path} (gim-morl {m['package_version']}, {m['format']})")
    typer.echo(f"  observation: {m['observation_space']}")
    typer.echo(f"  action:      {m['action_space']}")
    typer.echo(f"  network:     {m['network']}")
    trained = m.get("config", {})
    typer.echo(
        f"  trained:     sampler={trained.get('sampler', {}).get('name')} seed={trained.get('seed')} "
        f"budget={trained.get('budget', {}).get('name')}"
    )
    typer.echo(_format_skill_table(m["metrics"]))
    if video is not None:
        from gim.skills.clips import skill_clips

        for name, (file, clip) in skill_clips(lib, cfg, video, fmt, steps, every, fps, inches).items():
            typer.echo(f"wrote {file}: {name}, {clip}")
