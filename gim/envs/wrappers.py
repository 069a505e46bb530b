"""Wrappers that turn a gim env's vector reward into a scalar one."""

from __future__ import annotations

import gymnasium as gym
import numpy as np


def scalarise(reward: np.ndarray, preference: np.ndarray) -> float:
    """The paper's linear scalarisation ``f(r, P) = P . r``."""
    return float(np.dot(np.asarray(preference, dtype=np.float64), np.asarray(reward, dtype=np.float64)))


class LinearScalarisation(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """Scalar reward ``P . r`` for a fixed preference ``P``; the vector stays in ``info``."""

    def __init__(self, env: gym.Env, preference) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, preference=list(map(float, preference)))
        gym.Wrapper.__init__(self, env)
        n = env.unwrapped.reward_space.shape[0]
        self.preference = np.asarray(preference, dtype=np.float64).reshape(-1)
        if self.preference.shape[0] != n:
            raise ValueError(f"preference has {self.preference.shape[0]} weights, the env {n} objectives")

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        info = dict(info, vector_reward=reward)
        return obs, scalarise(reward, self.preference), terminated, truncated, info
