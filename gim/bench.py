"""Benchmarks (``gim bench``): speed measured as ratios within one run, printed as JSON."""

from __future__ import annotations

import time

import numpy as np

from gim.config import compose


def env_steps_per_second(env, steps: int, seed: int = 0) -> float:
    """Random-action env steps per second (resets included), one thread."""
    rng = np.random.default_rng(seed)
    actions = rng.uniform(-1.0, 1.0, size=(steps, 4)).astype(np.float32)
    env.reset(seed=seed)
    start = time.perf_counter()
    for a in actions:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    return steps / (time.perf_counter() - start)


def camera_frames_per_second(env, frames: int, seed: int = 0) -> float:
    """Camera frames per second alone, at random free poses of the env's robot."""
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    poses = [env.scenario.start_pose(rng, env) for _ in range(8)]
    start = time.perf_counter()
    for k in range(frames):
        env.camera.frame(poses[k % len(poses)])
    return frames / (time.perf_counter() - start)


def bench_env(overrides: list[str], scenarios: tuple[str, ...] = ("arena", "sar", "ts", "rg")) -> dict:
    """Env steps/s per scenario: raycast camera (compact and image formats) against TinyRenderer."""
    import torch

    from gim.envs import make_env

    torch.set_num_threads(1)
    out: dict = {}
    for name in scenarios:
        cfg = compose([*overrides, f"scenario={name}"])
        steps = int(cfg.budget.bench_steps)
        row = {}
        for label, kwargs, n in (
            ("raycast_compact", {"camera_backend": "raycast", "obs_format": "compact"}, steps),
            ("raycast_image", {"camera_backend": "raycast", "obs_format": "image"}, steps),
            ("tiny", {"camera_backend": "tiny", "obs_format": "image"}, max(50, steps // 10)),
        ):
            env = make_env(cfg, **kwargs)
            env_steps_per_second(env, min(100, n))  # warm up
            row[f"{label}_steps_per_s"] = round(env_steps_per_second(env, n), 1)
            if label != "raycast_image":
                row[f"{label}_camera_frames_per_s"] = round(camera_frames_per_second(env, n), 1)
            env.close()
        row["raycast_over_tiny"] = round(row["raycast_compact_steps_per_s"] / row["tiny_steps_per_s"], 2)
        row["camera_raycast_over_tiny"] = round(
            row["raycast_compact_camera_frames_per_s"] / row["tiny_camera_frames_per_s"], 2
        )
        row["image_over_compact"] = round(
            row["raycast_image_steps_per_s"] / row["raycast_compact_steps_per_s"], 3
        )
        out[name] = row
    return out
