"""GIM-MORL (this paper): IM-MORL's explorer and RFPB with HDDPG over the generic skill library."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np

from gim.morl.hddpg import HDDPG, SkillCriticHDDPG, SkillExecution, pre_tanh_abs_mean
from gim.morl.methods.im_morl import IMMORL
from gim.morl.replay import replay_states

#: the behaviour checks this process has made for skill lines, by library weights, device, env and tau: the check
#: is deterministic, and a process that runs several GIM-MORL runs on one library (a sweep's worker, the tests)
#: measures it once (2,400 control steps)
_checks: dict[tuple, dict] = {}


def skill_line(cfg, library) -> list[str]:
    """The skills along HDDPG's action, in order (``method.skill_order``): the library's (the table's) order, or
    the behaviour check's line with idle skills dropped (:func:`gim.skills.check.behaviour_order`)."""
    if str(getattr(cfg.method.skill_order, "value", cfg.method.skill_order)) == "behaviour":
        from omegaconf import OmegaConf

        from gim.skills.check import behaviour_order, check_library

        env, tau = OmegaConf.to_object(cfg.env), float(cfg.skill_learning.tau)
        key = (library.weights_digest(), str(library.device), repr(env), tau)
        if key not in _checks:
            if len(_checks) >= 16:
                _checks.clear()
            _checks[key] = check_library(library, env, tau)
        return behaviour_order(copy.deepcopy(_checks[key]))
    return list(library.names)


def ou_sigma_for_bins(bins: float, n_skills: int, ddpg) -> float:
    """The OU sigma whose stationary standard deviation is ``bins`` intervals of a line of ``n_skills`` skills
    (an interval is ``2 / n`` wide).  The discrete OU step ``x' = x - theta x dt + sigma sqrt(dt) N`` has the
    stationary variance ``sigma^2 dt / (2 theta dt - (theta dt)^2)``."""
    theta_dt = float(ddpg.ou_theta) * float(ddpg.ou_dt)
    return bins * (2.0 / n_skills) * float(np.sqrt((2 * theta_dt - theta_dt**2) / float(ddpg.ou_dt)))


class GIMMORL(IMMORL):
    """Explorer + RFPB + HDDPG: the policies choose skills, the skills drive the wheels.

    The skill line (``method.skill_order``): the table's order, or ``behaviour`` (the library's behaviour check,
    :func:`gim.skills.check.behaviour_order`: neighbours behave alike, idle skills dropped).  HDDPG's OU noise
    has a stationary standard deviation of ``method.noise_bins`` intervals of that line.  Every skill choice is
    counted per phase (``skill_choices.json``), and the finished run reports its actor's mean |pre-tanh|.
    """

    name = "gim_morl"
    uses_skills = True
    reward_key = "discounted_vector_reward"  # a skill's reward: its steps' discounted sum

    def skill_line(self) -> list[str]:
        return skill_line(self.cfg, self.library)

    def make_env(self):
        return self.skill_execution(self.recorder)

    def skill_execution(self, inner) -> SkillExecution:
        """The skill-level view of ``inner`` over this run's skill line (``self.line``)."""
        pref = np.full(self.n_objectives, 1.0 / self.n_objectives)
        m = self.cfg.method
        self.line = self.skill_line()
        index = [self.library.names.index(n) for n in self.line]
        return SkillExecution(inner, self.library, pref, int(m.skill_steps), float(m.ddpg.gamma), index)

    def ddpg_config(self):
        from omegaconf import OmegaConf

        ddpg = self.cfg.method.ddpg
        return OmegaConf.merge(
            ddpg, {"ou_sigma": ou_sigma_for_bins(float(self.cfg.method.noise_bins), len(self.line), ddpg)}
        )

    def optimiser_class(self):
        critic = str(getattr(self.cfg.method.critic, "value", self.cfg.method.critic))
        if critic != "skills":
            return HDDPG, {"skill_steps": int(self.cfg.method.skill_steps)}
        return SkillCriticHDDPG, {"skill_steps": int(self.cfg.method.skill_steps), "acting": self.acting()}

    def acting(self) -> str:
        """How HDDPG chooses its skills (``method.acting``): its actor's output, or its critic's best skill."""
        acting = self.cfg.method.get("acting", "critic")
        return str(getattr(acting, "value", acting))

    def train_block(self, block, episodes):
        self.env.phase = "train"
        return super().train_block(block, episodes)

    def test_block(self, preference, episodes, block):
        self.env.phase = "test"
        return super().test_block(preference, episodes, block)

    def save(self, folder: Path) -> None:
        super().save(folder)
        choices = {k: v.tolist() for k, v in self.env.choices.items()}
        (folder / "skill_choices.json").write_text(json.dumps(choices))

    def load(self, folder: Path) -> None:
        super().load(folder)
        f = folder / "skill_choices.json"
        if f.is_file():
            for k, v in json.loads(f.read_text()).items():
                self.env.choices[k] = np.asarray(v, dtype=np.int64)

    def write_records(self, folder) -> None:
        super().write_records(folder)
        names = self.library.names
        out = {
            "line": self.line,
            **{k: dict(zip(names, map(int, v), strict=True)) for k, v in self.env.choices.items()},
        }
        (Path(folder) / "skill_choices.json").write_text(json.dumps(out, indent=2))

    def run_metrics(self) -> dict[str, float]:
        obs = replay_states(self.model.replay_buffer)
        out = {"hddpg_pre_tanh_abs_mean": pre_tanh_abs_mean(self.model, obs)}
        if isinstance(self.model, SkillCriticHDDPG):
            out["hddpg_actor_follows_critic"] = self.model.actor_follows_critic(obs)
        return out

    def coverage_set(self):
        """IM-MORL's members; acting by the critic, each member keeps its critic too (it is the policy)."""
        members = super().coverage_set()
        if isinstance(self.model, SkillCriticHDDPG) and self.model.acting == "critic":  # what the model acts by
            for m in members:
                s = self.store.policies[tuple(m.region)]
                m.params.update({k: v for k, v in s.params.items() if k.startswith("critic.qf0.")})
        return members
