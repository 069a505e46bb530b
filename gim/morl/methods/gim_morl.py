"""GIM-MORL (this paper): IM-MORL's explorer and RFPB with HDDPG over the generic skill library."""

from __future__ import annotations

import numpy as np

from gim.morl.hddpg import HDDPG, SkillExecution
from gim.morl.methods.im_morl import IMMORL


class GIMMORL(IMMORL):
    """Explorer + RFPB + HDDPG: the policies choose skills, the skills drive the wheels."""

    name = "gim_morl"
    uses_skills = True
    reward_key = "discounted_vector_reward"  # a skill's reward: its steps' discounted sum

    def make_env(self):
        pref = np.full(self.n_objectives, 1.0 / self.n_objectives)
        m = self.cfg.method
        return SkillExecution(self.recorder, self.library, pref, int(m.skill_steps), float(m.ddpg.gamma))

    def optimiser_class(self):
        return HDDPG, {"skill_steps": int(self.cfg.method.skill_steps)}
