"""What every benchmark shares: an env's step rate, a spaces-only env, a filled replay buffer, a throwaway library."""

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


def box_env(obs_dim: int = 144, act_dim: int = 4):
    """An env of spaces only ([0, 1] observations, [-1, 1] actions, random steps): what timing an update on a
    filled replay buffer needs."""
    import gymnasium as gym

    class Spaces(gym.Env):
        observation_space = gym.spaces.Box(0.0, 1.0, (obs_dim,), np.float32)
        action_space = gym.spaces.Box(-1.0, 1.0, (act_dim,), np.float32)

        def reset(self, seed=None, options=None):
            return self.observation_space.sample(), {}

        def step(self, action):
            return self.observation_space.sample(), 0.0, False, False, {}

    return Spaces()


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


def throwaway_library(cfg, folder):
    """A skill library of the right shapes (seeded random actors) in ``folder``: enough to time a learner that
    uses skills on a fresh clone, where no phase 1 has run.  Not kept."""
    import gymnasium as gym
    import torch

    from gim.envs import make_env
    from gim.skills.library import SkillLibrary, actor_network
    from gim.skills.rewards import SKILL_NAMES

    env = make_env(compose(["scenario=arena"]))
    obs, act = env.observation_space, env.action_space
    env.close()
    torch.manual_seed(0)
    arch = list(cfg.skill_learning.ddpg.net_arch)
    actors = {n: actor_network(obs.shape[0], act.shape[0], arch) for n in SKILL_NAMES}
    box = gym.spaces.Box(0, 1, obs.shape)
    return SkillLibrary.save(folder, actors, box, gym.spaces.Box(-1, 1, act.shape), arch, {}, {})


def _library_for_timing(cfg, folder):
    """The newest library under ``runs_dir``, or a throwaway one of the same shapes (timing only)."""
    from gim.errors import UserError
    from gim.morl.preflight import resolve_library
    from gim.skills.library import SkillLibrary

    try:
        return resolve_library(cfg)
    except UserError:
        return SkillLibrary.load(throwaway_library(cfg, folder))
