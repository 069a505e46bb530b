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
        row["image_over_compact"] = round(row["raycast_image_steps_per_s"] / row["raycast_compact_steps_per_s"], 3)
        out[name] = row
    return out


def bench_skills(overrides: list[str], episodes: int = 4) -> dict:
    """Skill-training env steps/s (DDPG updates included): the learning cycle's against plain SB3 DDPG."""
    import torch
    from stable_baselines3 import DDPG
    from stable_baselines3.common.noise import OrnsteinUhlenbeckActionNoise

    from gim.ddpg import quiet_logger
    from gim.skills.env import SkillEnv
    from gim.skills.trainer import SkillTrainer

    torch.set_num_threads(1)
    cfg = compose([*overrides, "skill_learning.ddpg.learning_starts=150"])
    steps = episodes * int(cfg.env.sim.episode_steps)
    trainer = SkillTrainer(cfg)
    trainer.practise(0, 0)  # warm-up: fills past learning_starts
    start = time.perf_counter()
    for c in range(1, 1 + max(1, episodes // int(cfg.skill_learning.episodes_per_cycle))):
        trainer.practise(c, 0)
    ours_steps = (
        max(1, episodes // int(cfg.skill_learning.episodes_per_cycle))
        * int(cfg.skill_learning.episodes_per_cycle)
        * int(cfg.env.sim.episode_steps)
    )
    ours = ours_steps / (time.perf_counter() - start)
    trainer.close()
    d = cfg.skill_learning.ddpg
    env = SkillEnv("move_forward")
    plain = DDPG(
        "MlpPolicy",
        env,
        learning_rate=float(d.learning_rate),
        buffer_size=int(d.buffer_size),
        learning_starts=150,
        batch_size=int(d.batch_size),
        policy_kwargs={"net_arch": list(d.net_arch)},
        action_noise=OrnsteinUhlenbeckActionNoise(np.zeros(4), 0.2 * np.ones(4)),
        seed=0,
        device="cpu",
    )
    plain.set_logger(quiet_logger())
    plain.learn(int(cfg.env.sim.episode_steps))
    start = time.perf_counter()
    plain.learn(steps, reset_num_timesteps=False)
    base = steps / (time.perf_counter() - start)
    env.close()
    return {
        "learning_cycle_steps_per_s": round(ours, 1),
        "plain_sb3_ddpg_steps_per_s": round(base, 1),
        "ratio": round(ours / base, 3),
    }


def bench_morl(overrides: list[str], blocks: int = 2) -> dict:
    """Training throughput (env steps/s, updates included) of GIM-MORL and IM-MORL on TS."""
    import torch

    from gim.envs import make_env
    from gim.morl.methods import method_class
    from gim.morl.protocol import resolve_library

    torch.set_num_threads(1)
    out = {}
    for name in ("gim_morl", "im_morl"):
        cfg = compose([*overrides, f"method={name}", "scenario=ts", "protocol.episodes_per_preference=2"])
        env = make_env(cfg)
        library = resolve_library(cfg) if name == "gim_morl" else None
        method = method_class(name)(cfg, env, 0, library)
        method.train_block(0, 2)  # warm-up
        start = time.perf_counter()
        n = 0
        for b in range(1, 1 + blocks):
            _, records = method.train_block(b, 2)
            n += sum(r.length for r in records)
        out[f"{name}_steps_per_s"] = round(n / (time.perf_counter() - start), 1)
        method.close()
    out["gim_over_im"] = round(out["gim_morl_steps_per_s"] / out["im_morl_steps_per_s"], 2)
    return out


def _update_ms(model, n: int) -> float:
    """Milliseconds per gradient step of ``model.train`` on its filled replay buffer (after a warm-up)."""
    model.train(10, model.batch_size)
    start = time.perf_counter()
    model.train(n, model.batch_size)
    return (time.perf_counter() - start) / n * 1e3


def _filled(model, transitions: int, n_objectives: int = 0, seed: int = 0):
    """Fill a model's replay buffer with random transitions of its spaces (rewards: a vector when asked)."""
    rng = np.random.default_rng(seed)
    obs_dim, act_dim = model.observation_space.shape[0], model.action_space.shape[0]
    for _ in range(transitions):
        o = rng.random((1, obs_dim), dtype=np.float32)
        info = [{"vector_reward": rng.normal(size=n_objectives)}] if n_objectives else [{}]
        model.replay_buffer.add(
            o, o, rng.uniform(-1, 1, (1, act_dim)), np.array([rng.normal()]), np.array([False]), info
        )
    return model


def bench_update(overrides: list[str], updates: int = 200) -> dict:
    """One DDPG gradient step ([400, 300], batch 64, the 144-d observation): today's SB3 default against the
    project's learners (lean update, fused Adam, subnormals flushed), and TLO's vector-critic update against a
    scalar one, all in this process."""
    import gymnasium as gym
    import torch
    from stable_baselines3 import DDPG

    from gim.ddpg import PolicyDDPG, make_ddpg, quiet_logger
    from gim.morl.methods.tlo import TLODDPG

    class Spaces(gym.Env):
        observation_space = gym.spaces.Box(0.0, 1.0, (144,), np.float32)
        action_space = gym.spaces.Box(-1.0, 1.0, (4,), np.float32)

        def reset(self, seed=None, options=None):
            return self.observation_space.sample(), {}

        def step(self, action):
            return self.observation_space.sample(), 0.0, False, False, {}

    cfg = compose(overrides)
    d = cfg.skill_learning.ddpg
    torch.set_num_threads(1)
    plain_cfg = dict(d)
    plain_cfg["fused_adam"] = False
    from types import SimpleNamespace

    plain = _filled(make_ddpg(DDPG, Spaces(), SimpleNamespace(**plain_cfg), 0), 2000)
    ours = _filled(make_ddpg(PolicyDDPG, Spaces(), d, 0), 2000)
    tlo = _filled(make_ddpg(TLODDPG, Spaces(), d, 0, n_objectives=2), 2000, n_objectives=2)
    for m in (plain, ours, tlo):
        m.set_logger(quiet_logger())
    torch.set_flush_denormal(False)
    rows = {"sb3_default_ms": [], "ours_ms": [], "tlo_ms": []}
    for _ in range(3):  # interleaved repeats: the machine's load changes under all three alike
        torch.set_flush_denormal(False)
        rows["sb3_default_ms"].append(_update_ms(plain, updates))
        torch.set_flush_denormal(True)
        rows["ours_ms"].append(_update_ms(ours, updates))
        rows["tlo_ms"].append(_update_ms(tlo, updates))
    med = {k: float(np.median(v)) for k, v in rows.items()}
    return {
        **{k: round(v, 3) for k, v in med.items()},
        "ours_speedup_over_sb3_default": round(med["sb3_default_ms"] / med["ours_ms"], 3),
        "tlo_over_scalar": round(med["tlo_ms"] / med["ours_ms"], 3),
    }
