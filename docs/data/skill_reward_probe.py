"""One skill's DDPG trained alone, as phase 1 trains it, then measured by the behaviour check's probe.

Usage: python docs/data/skill_reward_probe.py SKILL VARIANT SEED [CYCLES [OVERRIDE ...]]

VARIANT names the skill rewards' version: ``v2`` (``gim.skills.rewards``, SKILL_REWARDS_VERSION 2), ``v1``
(the version before it, written out below) or ``rpm0`` (the quick turns only: their rpm from zero up, measured
and discarded).  Each cycle is phase 1's practice step (``episodes_per_cycle`` episodes of the default budget,
the trainer's seeding); CYCLES (default 5) is about what one skill gets in a 40-cycle default run.  Prints one
JSON line: the skill, variant, seed, cycles, the probe's medians and the check's verdict on this skill alone
with the Hydra OVERRIDEs (e.g. ``skill_learning.ddpg.learning_rate=1e-4``; ``actor_lr=1e-4`` sets the actor's
rate alone, the critic keeping the config's) and the trained actor's mean
|pre-tanh| on the 12 start observations.  Since commit ``d4b6944`` phase 1's default has the pre-tanh bound
(``skill_learning.ddpg.pre_tanh_penalty=0.01``); the committed probe tables were measured before it, and
``skill_learning.ddpg.pre_tanh_penalty=0`` reproduces them.  The quick skills' criterion compares with the plain
skill's rpm, which needs the whole library; a plain skill's rpm is at most RPM_PLAIN_MAX = 0.6.
"""

from __future__ import annotations

import dataclasses
import json
import sys

import numpy as np
import torch

from gim.config import compose
from gim.ddpg import SkillDDPG, configure_torch, make_ddpg
from gim.runs import stream_seed
from gim.skills import rewards as R
from gim.skills.check import probe
from gim.skills.env import SkillEnv
from gim.skills.trainer import practise


def _v1_quick(plain_skill):
    """Version 1 of a quick skill: the rpm only above RPM_PLAIN_MAX (0 below), with its plain skill's behaviour."""

    def reward(x: R.SkillInput) -> float:
        return x.rpm if x.rpm > R.RPM_PLAIN_MAX + 1e-12 and plain_skill(dataclasses.replace(x, rpm=0.0)) else 0.0

    return reward


def _v1_turn_around(x: R.SkillInput) -> float:
    """Version 1 of turn around: 1 from TURN_AROUND_DEG on, 0 below."""
    return 1.0 if x.heading_change_deg >= R.TURN_AROUND_DEG else 0.0


def _rpm0_quick_turn(sign: int):
    """Measured and discarded: a quick turn rewarded by its rpm from zero up (as quick forward is in version 2)."""

    def reward(x: R.SkillInput) -> float:
        force = x.force_right > x.force_left if sign > 0 else x.force_right < x.force_left
        return x.rpm if force and R.both(x, +1) and R.turning(x, sign) else 0.0

    return reward


RPM0 = {"quick_turn_right": _rpm0_quick_turn(+1), "quick_turn_left": _rpm0_quick_turn(-1)}

#: skill rewards version 1 (SKILL_REWARDS_VERSION 1); "v2" is gim.skills.rewards as committed
V1 = {
    "quick_forward": _v1_quick(R.move_forward),
    "quick_backward": _v1_quick(R.move_backward),
    "quick_turn_right": _v1_quick(R.turn_right),
    "quick_turn_left": _v1_quick(R.turn_left),
    "turn_around": _v1_turn_around,
}


class OneSkill:
    def __init__(self, name, actor):
        self.name, self.actor = name, actor

    def act(self, skill, obs):
        with torch.no_grad():
            return self.actor(torch.as_tensor(obs, dtype=torch.float32).reshape(1, -1)).numpy()[0]


def main(name: str, variant: str, seed: int, cycles: int = 5, overrides: tuple[str, ...] = ()) -> dict:
    actor_lr = [float(o.split("=", 1)[1]) for o in overrides if o.startswith("actor_lr=")]
    cfg = compose(["budget=default", f"seed={seed}", *(o for o in overrides if not o.startswith("actor_lr="))])
    device = configure_torch(cfg.compute)
    skill = R.skill_by_name(name)
    if variant in ("v1", "rpm0"):
        skill = dataclasses.replace(skill, reward={"v1": V1, "rpm0": RPM0}[variant][name])
    elif variant != "v2":
        raise SystemExit(f"variant must be v1, v2 or rpm0, not {variant!r}")
    env = SkillEnv(skill, dict(cfg.env), float(cfg.skill_learning.tau))
    k = R.SKILL_NAMES.index(name)
    model = make_ddpg(SkillDDPG, env, cfg.skill_learning.ddpg, stream_seed(seed, k, 11), device, True)
    if actor_lr:  # the original DDPG's split (actor 1e-4, critic 1e-3): SB3 sets one rate for both at each update
        update = model._update_learning_rate

        def split_rates(optimizers):
            update(optimizers)
            for group in model.actor.optimizer.param_groups:
                group["lr"] = actor_lr[0]

        model._update_learning_rate = split_rates
    steps = int(cfg.skill_learning.episodes_per_cycle) * int(cfg.env.sim.episode_steps)
    for c in range(cycles):
        practise(model, env, seed, c, steps)
    b = probe(OneSkill(name, model.actor), name, dict(cfg.env), float(cfg.skill_learning.tau))
    obs = []
    for k in range(12):  # the actor's mean |pre-tanh| on the probe's start observations
        o, _ = env.reset(seed=k)
        obs.append(o)
    with torch.no_grad():
        pre = float(model.actor.mu[:-1](torch.as_tensor(np.array(obs), dtype=torch.float32)).abs().mean())
    env.close()
    out = {"skill": name, "variant": variant, "seed": seed, "cycles": cycles, "overrides": " ".join(overrides)}
    out.update({**dataclasses.asdict(b), "pre_tanh_abs_mean": pre})
    return {k: (round(v, 4) if isinstance(v, float) else v) for k, v in out.items()}


if __name__ == "__main__":
    torch.set_num_threads(1)
    a = sys.argv[1:]
    print(json.dumps(main(a[0], a[1], int(a[2]), int(a[3]) if len(a) > 3 else 5, tuple(a[4:]))), flush=True)
