"""The ``gim`` command line (Typer): composes the Hydra config, validates, dispatches.

Every command takes Hydra-style ``key=value`` overrides.  Bad input of any
kind ends with one line on stderr and exit code 2, before anything is written.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated

import typer

from gim.errors import UserError

app = typer.Typer(add_completion=False, no_args_is_help=True, help=__doc__.splitlines()[0])
envs_app = typer.Typer(no_args_is_help=True, help="The PyBullet robot envs: list them, look at a layout.")
skills_app = typer.Typer(no_args_is_help=True, help="Phase 1: the generic skills and their samplers.")
morl_app = typer.Typer(no_args_is_help=True, help="Phase 2: policy coverage sets on the scenarios.")
lifelong_app = typer.Typer(
    no_args_is_help=True, help="Beyond the paper: one robot in one world; a drift alarm starts phase 2 by itself."
)
app.add_typer(envs_app, name="envs")
app.add_typer(skills_app, name="skills")
app.add_typer(morl_app, name="morl")
app.add_typer(lifelong_app, name="lifelong")

Overrides = Annotated[list[str] | None, typer.Argument(help="Hydra overrides, key=value")]


# -- envs ----------------------------------------------------------------------
@envs_app.command("list")
def envs_list() -> None:
    """Print every registered env id with its observation, action and reward spaces."""
    import gymnasium as gym

    from gim.envs import env_ids

    for name, env_id in env_ids().items():
        env = gym.make(env_id, disable_env_checker=True)
        u = env.unwrapped
        objectives = ", ".join(u.scenario.objectives) or "none"
        typer.echo(f"{env_id}  (scenario={name})")
        typer.echo(f"  observation: {u.observation_space}")
        typer.echo(f"  action:      {u.action_space}")
        typer.echo(f"  reward:      {u.reward_space}  objectives: [{objectives}]")
        env.close()


Every = Annotated[int, typer.Option("--every", help="a clip frame every N control steps")]
Fps = Annotated[float, typer.Option("--fps", help="frames per second of the clip")]


@envs_app.command("show")
def envs_show(
    overrides: Overrides = None,
    out: Annotated[
        Path | None, typer.Option("--out", help="folder for layout.png and camera.png (default runs/envs)")
    ] = None,
    video: Annotated[Path | None, typer.Option("--video", help="FILE.mp4 or FILE.gif: a clip of one episode")] = None,
    actions: Annotated[
        str | None,
        typer.Option("--actions", help="the clip's actions: a,b,c,d (constant) or a .csv/.npy file (default random)"),
    ] = None,
    steps: Annotated[int | None, typer.Option("--steps", help="end the clip after N steps")] = None,
    every: Every = 2,
    fps: Fps = 10.0,
) -> None:
    """Write a top-down picture of a layout and the camera frame; print the sensors.

    With --video, a clip of one episode instead (the pictures too when --out is given): the robot's trail,
    the step and the vector return in the corner; random wheel controls (seeded by seed=) unless --actions.
    """
    from gim.config import compose
    from gim.envs import make_env
    from gim.envs.render import save_camera_png, save_layout_png
    from gim.envs.sensors import SENSOR_ANGLES_DEG
    from gim.runs import check_writable

    cfg = compose(overrides)
    if video is not None:
        from gim.envs.video import check_every, check_video_path

        check_video_path(video)
        check_every(every)
        if steps is not None and steps < 1:
            raise UserError(f"--steps must be at least 1 (got {steps})")
        if fps <= 0:
            raise UserError(f"--fps must be positive (got {fps:g})")
    if out is None and video is None:
        out = Path("runs/envs")
    if out is not None:
        check_writable(out, "--out")
    env = make_env(cfg)
    try:
        if video is not None:
            from gim.envs.video import episode_actions

            act, rows = episode_actions(actions, env.action_space.shape, int(cfg.seed))
            limit = min([n for n in (steps, rows) if n is not None], default=None)
            caption = "random actions" if actions is None else f"actions: {actions}"
            _envs_clip(env, cfg, video, act, limit, every, fps, caption)
        env.reset(seed=int(cfg.seed))
        if out is not None:
            out.mkdir(parents=True, exist_ok=True)
            layout, camera = out / "layout.png", out / "camera.png"
            save_layout_png(env, layout)
            save_camera_png(env, camera)
        x, y, yaw = env.pose
        typer.echo(f"{cfg.scenario.name} layout_seed={cfg.seed}: robot at ({x:.2f}, {y:.2f}) yaw {yaw:.2f} rad")
        for o in env.objects:
            extra = f" value {o.value:g}" if o.kind == "treasure" else ""
            typer.echo(f"  {o.kind:9s} ({o.xy[0]:+.2f}, {o.xy[1]:+.2f}){extra}")
        typer.echo("proximity sensors (angle deg: reading, 1 = nothing within range)")
        readings = env.last_sensors
        typer.echo("  " + "  ".join(f"{a:+.0f}:{r:.2f}" for a, r in zip(SENSOR_ANGLES_DEG, readings, strict=True)))
        if out is not None:
            typer.echo(f"wrote {layout} and {camera}")
    finally:
        env.close()


def _envs_clip(env, cfg, video: Path, act, steps: int | None, every: int, fps: float, caption: str) -> None:
    """One episode of ``gim envs show --video`` (reset seed: the layout seed)."""
    from gim.envs.video import ClipRecorder, describe, record_episode, write_clip

    clip = ClipRecorder(env, every, title=f"{env.scenario.label or env.scenario.name} layout_seed={int(cfg.seed)}")
    clip.caption = caption
    frames = record_episode(clip, clip, act, max_steps=steps, seed=int(cfg.seed))
    write_clip(frames, video, fps)
    typer.echo(f"wrote {video}: {describe(clip)}")


# -- phases (filled in by later issues) -------------------------------------------
Multirun = Annotated[bool, typer.Option("-m", "--multirun", help="sweep with Hydra multirun")]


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
) -> None:
    """Print a skill library's manifest; with overrides, check it fits the env they describe.

    With --video DIR, a short clip of every skill in the static arena (bounce back and turn around start
    facing an obstacle, as in training), the skill's reward so far in the corner.
    """
    from gim.skills.library import SkillLibrary

    if video is not None:
        from gim.envs.video import check_every
        from gim.runs import check_writable

        if fmt not in ("mp4", "gif"):
            raise UserError(f"--format must be mp4 or gif (got '{fmt}')")
        if steps < 1:
            raise UserError(f"--steps must be at least 1 (got {steps})")
        check_every(every)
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

        for name, (file, clip) in skill_clips(lib, cfg, video, fmt, steps, every, fps).items():
            typer.echo(f"wrote {file}: {name}, {clip}")


def _morl_job(cfg) -> dict:
    from gim.morl.protocol import run_protocol

    return run_protocol(cfg)


@morl_app.command("run")
def morl_run(overrides: Overrides = None, multirun: Multirun = False) -> None:
    """One method on one scenario: scenario=sar|ts|rg stationary=true|false method=... seed=N budget=..."""
    from gim.launch import run_single, run_sweep

    overrides = list(overrides or [])
    if multirun:
        from gim.morl.protocol import sweep_preflight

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
) -> None:
    """One test episode of the coverage-set member that serves a preference (chosen by the method's own test
    rule), from the start of that preference's test block (its layout and start pose; a preference outside the
    run's test preferences: the test phase's first episode); GIM-MORL's skill at each decision is printed
    and written on the frames, the vector return in the corner.  No noise, no learning."""
    import numpy as np

    from gim.morl.playback import load_run, parse_weights, show_run
    from gim.morl.protocol import check_preference

    given: dict[str, str] = {}
    for a in args or []:
        key, eq, value = a.partition("=")
        if not eq or key not in ("preference", "skills", "runs_dir"):
            raise UserError(
                f"unknown argument '{a}'; gim morl show RUN_DIR takes preference=w1,w2, skills=PATH and runs_dir=PATH"
            )
        given[key] = value
    weights = parse_weights(given.pop("preference")) if "preference" in given else None
    if video is not None:
        from gim.envs.video import check_every, check_video_path

        check_video_path(video)
        check_every(every)
        if fps <= 0:
            raise UserError(f"--fps must be positive (got {fps:g})")
    run = load_run(run_dir, **given)
    first = np.asarray(run.test_preferences[0], dtype=np.float64)
    preference = check_preference(first if weights is None else weights, first.size, str(run.cfg.scenario.name))
    shown = show_run(run, preference, video, every, fps)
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
    import tempfile

    from gim.config import compose
    from gim.evaluation.report import (
        build_report,
        load_records,
        log_statistics,
        method_key,
        records_from_mlflow,
        write_report,
    )
    from gim.runs import check_writable

    methods = list(dict.fromkeys(method_key(m) for m in compare.split(",") if m.strip()))  # case-folded, once each
    if not methods:
        raise UserError("--compare is empty; name methods like ols,tlo,im-morl")
    cfg = compose(list(overrides or []))
    from gim.envs.scenarios import scenarios

    references = {s: list(compose([f"scenario={s}"]).scenario.hv_reference) for s in scenarios()}
    expected = None
    if seeds:
        try:
            a, _, b = seeds.partition("-")
            lo, hi = int(a), int(b or a)
        except ValueError as exc:
            raise UserError(f"bad --seeds '{seeds}'; write a range like 0-5") from exc
        if lo < 0 or hi < lo:
            raise UserError(f"bad --seeds '{seeds}': a range runs upwards from 0, like {min(lo, hi)}-{max(lo, hi)}")
        expected = list(range(lo, hi + 1))
    if experiment:
        source = records_from_mlflow(experiment, cfg.runs_dir, Path(tempfile.mkdtemp(prefix="gim-records-")))
    else:
        source = runs or Path(cfg.runs_dir)
    records = load_records(source)
    md, figs, result = build_report(records, methods, references, expected, runs=source)
    target = out or (Path(cfg.runs_dir) / "report")
    check_writable(target, "--out")
    html, mdfile = write_report(md, figs, target)
    inputs = {
        "records": experiment and f"mlflow experiment {experiment}" or str(Path(source).resolve()),
        "compare": ",".join(methods),
        "seeds": seeds or "as found",
        "out": str(Path(target).resolve()),
        "budgets": ",".join(sorted(set(result["df"].budget))) if not result["df"].empty else "n/a",
        "runs_dir": str(cfg.runs_dir),
    }
    log_statistics(result, target, cfg.experiment, cfg.runs_dir, records.morl, inputs)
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
) -> None:
    """The whole paper: skills (GIME, random), every method x scenario x group x seed, then the report."""
    from gim.reproduce import reproduce

    overrides = list(overrides or [])
    reproduce(overrides, launcher, extensions)
    runs = next((o.split("=", 1)[1] for o in overrides if o.startswith("runs_dir=")), None)
    n = int(__import__("gim.config", fromlist=["compose"]).compose(overrides).budget.seeds)
    report(
        compare="ols,tlo,im-morl",
        runs=Path(runs) if runs else None,
        experiment=None,
        out=None,
        seeds=f"0-{n - 1}",
        overrides=[o for o in overrides if o.startswith("runs_dir=")],
    )


# -- bench ---------------------------------------------------------------------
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


def main() -> None:
    """Console entry point: a UserError becomes one line on stderr and exit code 2; SIGINT and SIGTERM one line
    saying where the run resumes from, and exit code 130 or 143."""
    import signal

    from gim.errors import Interrupted, raise_interrupted

    signal.signal(signal.SIGINT, raise_interrupted)
    signal.signal(signal.SIGTERM, raise_interrupted)
    try:
        code = app(standalone_mode=False)
    except Interrupted as exc:
        name = signal.Signals(exc.signum).name
        typer.echo(f"gim: interrupted by {name}; {exc.where or 'finished runs are kept'}", err=True)
        sys.exit(exc.exit_code)
    except UserError as exc:
        typer.echo(f"gim: error: {exc}", err=True)
        sys.exit(2)
    except SystemExit:
        raise
    except Exception as exc:  # a full disk; click's own usage errors
        import click

        from gim.errors import disk_full

        full = disk_full(exc)
        if full:  # the checkpoint the run wrote last is whole (each is a new folder, its pointer written atomically)
            typer.echo(f"gim: error: {full}; free space and run the same command again to resume", err=True)
            sys.exit(2)

        if isinstance(exc, click.exceptions.ClickException):
            typer.echo(f"gim: error: {exc.format_message()}", err=True)
            sys.exit(2)
        if isinstance(exc, click.exceptions.Abort):
            sys.exit(130)
        raise
    if isinstance(code, int) and code != 0:  # an Exit(code) Typer returned instead of raising
        sys.exit(code)


if __name__ == "__main__":
    main()
