"""A sanity baseline (not in the paper): pick a skill of the library uniformly at random at every decision."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gim.morl.hddpg import SkillExecution
from gim.morl.methods.base import Method
from gim.skills.trainer import stream_seed


class RandomSkills(Method):
    """No training; in testing every skill choice is uniform over the library."""

    name = "random_skills"
    uses_skills = True

    def __init__(self, cfg, env, seed, library=None) -> None:
        super().__init__(cfg, env, seed, library)
        n = self.n_objectives
        m = cfg.method
        self.env = SkillExecution(self.recorder, library, np.full(n, 1.0 / n), int(m.skill_steps), 0.99)

    def n_train_blocks(self) -> int:
        return 1

    def train_block(self, block: int):
        return np.full(self.n_objectives, 1.0 / self.n_objectives), []

    def test_block(self, preference, episodes, block):
        rng = np.random.default_rng(stream_seed(self.seed, 2, block))
        self.recorder.unwrapped.rebuild()
        self.env.preference = np.asarray(preference, dtype=np.float64)
        self.recorder.pop()
        for e in range(int(episodes)):
            self.env.reset(seed=stream_seed(self.seed, 2, block, e))
            done = False
            while not done:
                _, _, term, trunc, _ = self.env.step(rng.uniform(-1, 1, 1))
                done = term or trunc
        return self.recorder.pop()

    def save(self, folder: Path) -> None:
        folder.mkdir(parents=True, exist_ok=True)

    def load(self, folder: Path) -> None:
        pass

    def coverage_set(self):
        return []
