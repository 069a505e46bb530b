"""The one interface every compared method implements, and the episode recorder they share."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from omegaconf import DictConfig

from gim.skills.library import SkillLibrary


@dataclass
class EpisodeRecord:
    """One finished episode: its undiscounted vector return and length."""

    vector_return: np.ndarray
    length: int


class EpisodeRecorder(gym.Wrapper):
    """Records every finished episode's vector return (sits right on the scenario env)."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.finished: list[EpisodeRecord] = []
        self._ret: np.ndarray | None = None
        self._len = 0

    def reset(self, **kwargs):
        self._ret, self._len = None, 0  # an unfinished episode is dropped
        return self.env.reset(**kwargs)

    def step(self, action):
        obs, r, terminated, truncated, info = self.env.step(action)
        self._ret = np.array(r, dtype=np.float64) if self._ret is None else self._ret + r
        self._len += 1
        if terminated or truncated:
            self.finished.append(EpisodeRecord(self._ret, self._len))
            self._ret, self._len = None, 0
        return obs, r, terminated, truncated, info

    def pop(self) -> list[EpisodeRecord]:
        out, self.finished = self.finished, []
        return out


class Method(ABC):
    """A MORL method: builds a coverage set in the training phase, serves preferences in testing.

    The protocol calls ``train_block(b)`` for ``b = 0 .. n_train_blocks() - 1``,
    then ``test_block(preference, episodes, b)`` for each test preference; it
    checkpoints with ``save``/``load`` between blocks.
    """

    name: str = ""
    uses_skills: bool = False

    def __init__(self, cfg: DictConfig, env: gym.Env, seed: int, library: SkillLibrary | None = None) -> None:
        self.cfg = cfg
        self.seed = int(seed)
        self.library = library
        self.recorder = EpisodeRecorder(env)
        self.n_objectives = int(env.unwrapped.reward_space.shape[0])

    @abstractmethod
    def n_train_blocks(self) -> int:
        """How many training blocks the training phase has."""

    @abstractmethod
    def train_block(self, block: int) -> tuple[np.ndarray, list[EpisodeRecord]]:
        """One training block; returns the preference it trained on and its episodes."""

    @abstractmethod
    def test_block(self, preference: np.ndarray, episodes: int, block: int) -> list[EpisodeRecord]:
        """Serve ``preference`` for ``episodes`` episodes; returns them."""

    @abstractmethod
    def save(self, folder: Path) -> None:
        """Write everything needed to continue after this block."""

    @abstractmethod
    def load(self, folder: Path) -> None:
        """Read what ``save`` wrote."""

    @abstractmethod
    def coverage_set(self) -> list[dict[str, Any]]:
        """The policies: dicts with ``name``, ``params`` (tensors) and ``meta`` (JSON-able)."""

    def close(self) -> None:
        self.recorder.close()
