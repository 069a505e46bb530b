"""A floor of the comparison (not in the paper): the four wheel controls drawn uniformly at random at every step."""

from __future__ import annotations

import numpy as np

from gim.morl.methods.base import TEST_STREAM, Floor, play
from gim.runs import stream_seed


class RandomActions(Floor):
    """No training; in testing every atomic action is uniform over the action space ``[-1, 1]^4``."""

    name = "random_actions"

    def test_block(self, preference, episodes, block):
        rng = np.random.default_rng(stream_seed(self.seed, TEST_STREAM, block))
        shape = self.recorder.action_space.shape
        self.recorder.unwrapped.rebuild()
        self.recorder.pop()
        seeds = [stream_seed(self.seed, TEST_STREAM, block, e) for e in range(episodes)]
        play(self.recorder, lambda obs: rng.uniform(-1.0, 1.0, shape).astype(np.float32), seeds)
        return self.recorder.pop()
