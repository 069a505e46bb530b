"""A floor of the comparison (not in the paper): the four wheel controls drawn uniformly at random at every step."""

from __future__ import annotations

import numpy as np

from gim.morl.methods.base import Floor


class RandomActions(Floor):
    """No training; in testing every atomic action is uniform over the action space ``[-1, 1]^4``."""

    name = "random_actions"

    def test_block(self, preference, episodes, block):
        shape = self.recorder.action_space.shape
        return self.random_block(
            self.recorder, lambda rng: rng.uniform(-1.0, 1.0, shape).astype(np.float32), block, episodes
        )
