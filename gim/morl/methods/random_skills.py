"""A floor of the comparison (not in the paper): a skill of the library chosen uniformly at random at every decision."""

from __future__ import annotations

import numpy as np

from gim.morl.hddpg import SkillExecution
from gim.morl.methods.base import Floor


class RandomSkills(Floor):
    """No training; in testing every skill choice is uniform over the skill line GIM-MORL would use
    (``method.skill_order``, GIM-MORL's default: the behaviour check's line, idle skills dropped), ``skill_steps``
    steps each."""

    name = "random_skills"
    uses_skills = True

    def __init__(self, cfg, env, seed, library=None, device=None) -> None:
        super().__init__(cfg, env, seed, library, device)
        from gim.morl.methods.gim_morl import skill_line

        n = self.n_objectives
        line = [library.names.index(s) for s in skill_line(cfg, library)]
        self.env = SkillExecution(self.recorder, library, np.full(n, 1.0 / n), int(cfg.method.skill_steps), 0.99, line)

    def test_block(self, preference, episodes, block):
        self.env.preference = np.asarray(preference, dtype=np.float64)
        return self.random_block(self.env, lambda rng: rng.uniform(-1, 1, 1), block, episodes)
