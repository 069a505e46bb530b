"""``gim envs``: list the registered envs, picture a layout, a clip of one episode."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from gim.cli import Every, Fps, Overrides, Size, envs_app
from gim.errors import UserError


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
    size: Size = 240,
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
        from gim.envs.video import check_every, check_size, check_video_path

        check_video_path(video)
        check_every(every)
        inches = check_size(size)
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
            _envs_clip(env, cfg, video, act, limit, every, fps, caption, inches)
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


def _envs_clip(
    env, cfg, video: Path, act, steps: int | None, every: int, fps: float, caption: str, inches: float
) -> None:
    """One episode of ``gim envs show --video`` (reset seed: the layout seed)."""
    from gim.envs.video import ClipRecorder, describe, record_episode, write_clip

    clip = ClipRecorder(
        env, every, title=f"{env.scenario.label or env.scenario.name} layout_seed={int(cfg.seed)}", inches=inches
    )
    clip.caption = caption
    frames = record_episode(clip, clip, act, max_steps=steps, seed=int(cfg.seed))
    write_clip(frames, video, fps)
    typer.echo(f"wrote {video}: {describe(clip)}")
