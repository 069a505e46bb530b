"""``gim skills show PATH --video DIR``: one short clip per skill of a library, so a user sees what each does.

Each skill drives the robot alone in the static arena (its skill env,
:class:`gim.skills.env.SkillEnv`: bounce back and turn around start facing an
obstacle, as in training) for ``steps`` control steps; the frame's caption
names the skill and its success ratio in training, its corner holds the skill reward so far.
"""

from __future__ import annotations

from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from gim.runs import stream_seed

CLIP_STREAM = 0x636C6970  # the clips' reset seeds, apart from training's


def skill_clips(
    library,
    cfg: DictConfig,
    folder: Path,
    fmt: str = "mp4",
    steps: int = 40,
    every: int = 2,
    fps: float = 10,
    inches: float | None = None,
) -> dict[str, tuple[Path, str]]:
    """Write ``folder/<skill>.<fmt>`` for every skill; returns ``{skill: (file, description)}``."""
    from gim.envs.video import FRAME_INCHES, ClipRecorder, describe, record_episode, write_clip
    from gim.skills.env import SkillEnv

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    env_cfg = OmegaConf.to_object(cfg.env)
    out: dict[str, tuple[Path, str]] = {}
    for j, name in enumerate(library.names):
        env = SkillEnv(name, env_cfg)
        try:
            title = f"skill {j + 1}: {name.replace('_', ' ')}"
            clip = ClipRecorder(env, every, robot=env.arena, title=title, inches=inches or FRAME_INCHES)
            success = library.manifest.get("metrics", {}).get("success", {}).get(name)
            trained = f" (success in training {success:.2f})" if success is not None else ""
            clip.caption = name.replace("_", " ") + trained
            frames = record_episode(
                clip,
                clip,
                lambda obs, name=name: library.act(name, obs),
                max_steps=steps,
                seed=stream_seed(int(cfg.seed), CLIP_STREAM, j),
            )
            file = write_clip(frames, folder / f"{name}.{fmt}", fps)
            out[name] = (file, describe(clip))
        finally:
            env.close()
    return out


__all__ = ["skill_clips"]
