"""The env's speed (raycast against TinyRenderer) and a run's fixed start-up cost."""

from __future__ import annotations

import time

import numpy as np

from gim.bench.common import camera_frames_per_second, env_steps_per_second
from gim.config import compose


def bench_env(overrides: list[str], scenarios: tuple[str, ...] | None = None) -> dict:
    """Env steps/s per scenario: raycast camera (compact and image formats) against TinyRenderer."""
    import torch

    from gim.envs import make_env

    torch.set_num_threads(1)
    out: dict = {}
    from gim.envs.scenarios import scenarios as registered_scenarios

    for name in scenarios or registered_scenarios(None):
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
        row["image_over_compact"] = round(row["raycast_image_steps_per_s"] / row["raycast_compact_steps_per_s"], 3)
        out[name] = row
    return out


def bench_startup(overrides: list[str]) -> dict:
    """Fixed cost per run: ``gim --help``; a whole smoke floor run as its own process; and inside one worker
    process (as in a sweep or ``gim reproduce``), a run's time beyond its episodes (MLflow, config, env build)."""
    import os
    import subprocess
    import sys
    import tempfile

    from gim.morl.protocol import run_protocol

    out: dict = {}
    with tempfile.TemporaryDirectory(prefix="gim-bench-") as tmp:
        env = dict(os.environ, MLFLOW_TRACKING_URI=f"sqlite:///{tmp}/mlflow.db")
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "gim.cli", "--help"], capture_output=True, env=env, check=True)
        out["help_s"] = round(time.perf_counter() - start, 3)
        start = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "gim.cli", "morl", "run", "method=random_actions", f"runs_dir={tmp}/a"],
            capture_output=True,
            env=env,
            check=True,
        )
        out["smoke_floor_run_own_process_s"] = round(time.perf_counter() - start, 3)
        old = os.environ.get("MLFLOW_TRACKING_URI")
        os.environ["MLFLOW_TRACKING_URI"] = env["MLFLOW_TRACKING_URI"]
        try:
            times = []
            for seed in (0, 1, 2):
                cfg = compose([*overrides, "method=random_actions", f"seed={seed}", f"runs_dir={tmp}/b"])
                start = time.perf_counter()
                run_protocol(cfg, progress=False)
                times.append(time.perf_counter() - start)
            from gim.envs import make_env

            e = make_env(compose([*overrides, "scenario=ts"]))
            step_s = 1.0 / env_steps_per_second(e, 600)
            e.close()
            episodes = 10 * int(cfg.protocol.test_episodes) * int(cfg.env.sim.episode_steps)
            fixed = [t - episodes * step_s for t in times[1:]]  # the first run pays the worker's imports
        finally:
            if old is None:
                os.environ.pop("MLFLOW_TRACKING_URI", None)
            else:
                os.environ["MLFLOW_TRACKING_URI"] = old
    out["in_worker_run_s"] = round(float(np.median(times[1:])), 3)
    out["in_worker_fixed_cost_s"] = round(float(np.median(fixed)), 3)
    return out
