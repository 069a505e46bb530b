"""A policy coverage set: its members (:class:`CoverageMember`), and a finished run's set as an agent that other
MORL code can evaluate.

MORL-Baselines' evaluation (``morl_baselines.common.evaluation.eval_mo`` and ``policy_evaluation_mo``) plays
an episode by calling ``agent.eval(obs, w)`` for each step's action and discounts with ``agent.gamma``.
:class:`CoverageSetAgent` gives a run folder that interface: the member serving ``w`` is chosen by the
method's own test rule (``max w . V`` for OLS and TLO, RFPB's bootstrap for IM-MORL and GIM-MORL, as in
``gim morl show``) and acts deterministically, without learning.  A skill method's member chooses a skill
on its run's skill line every ``method.skill_steps`` steps and the skill's actor drives the wheels in
between; :meth:`CoverageSetAgent.env` gives the run's own env, which also restarts that skill clock at each
reset (pass it to the evaluation, or call :meth:`reset_skill_clock` after your own resets).

    agent = CoverageSetAgent("runs/morl/ts/stationary/gim_morl/seed0")
    env = agent.env()
    policy_evaluation_mo(agent, env, np.array([0.7, 0.3]), rep=5)
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from gim.errors import UserError


@dataclass(frozen=True)
class CoverageMember:
    """One policy of a coverage set: its name, its actor's parameters, and what its method's test rule reads.

    ``region`` is the preference region it serves (RFPB's fuzzy region for IM-MORL and GIM-MORL, OLS's corner
    weight, TLO's ``[primary objective, threshold]``); ``value`` its value vector V (OLS and TLO serve
    ``max w . V``); ``beta`` its robustness (RFPB's choice); ``weight`` and ``threshold`` OLS's and TLO's own
    coordinates.  A field a method does not use is None and is left out of the run's ``manifest.json``."""

    name: str
    params: dict[str, Any]
    region: list
    value: list[float] | None = None
    beta: float | None = None
    weight: list[float] | None = None
    threshold: float | None = None

    #: the manifest's keys after ``name``, in this order
    FIELDS = ("region", "weight", "threshold", "beta", "value")

    def manifest(self) -> dict[str, Any]:
        """Its ``coverage_set/manifest.json`` entry (no parameters: those are in ``policies.safetensors``)."""
        return {"name": self.name, **{k: getattr(self, k) for k in self.FIELDS if getattr(self, k) is not None}}

    @classmethod
    def from_manifest(cls, entry: dict[str, Any], params: dict[str, Any]) -> CoverageMember:
        """The member a manifest entry names, with its parameters (UserError, one line, for a malformed entry)."""
        unknown = set(entry) - {"name", *cls.FIELDS}
        if "name" not in entry or "region" not in entry or unknown:
            raise UserError(f"a coverage-set manifest entry is malformed: {sorted(entry)}")
        return cls(params=params, **entry)


class CoverageSetAgent:
    """``eval(obs, w)`` and ``gamma`` over a finished run folder's coverage set."""

    def __init__(self, folder: str | Path, **overrides: str) -> None:
        from gim.morl.methods import method_class
        from gim.morl.playback import check_plays_back, load_run, run_skill_line
        from gim.morl.preflight import resolve_library

        self.run = load_run(folder, **overrides)
        cfg = self.run.cfg
        self.method = method_class(cfg.method.name)
        check_plays_back(self.run, self.method)
        if not self.method.learns or not self.run.members:
            raise UserError(f"{self.run.folder}: {cfg.method.name} kept no policies to evaluate")
        self.gamma = float(cfg.method.ddpg.gamma)
        self.library = resolve_library(cfg, "cpu") if self.method.uses_skills else None
        self.line = run_skill_line(self.run, self.library) if self.library is not None else []
        self.skill_steps = int(cfg.method.skill_steps) if self.library is not None else 1
        self._actors: dict[str, Any] = {}
        self._skill: int | None = None
        self._left = 0

    def member(self, w: np.ndarray) -> CoverageMember:
        """The coverage-set member serving ``w`` (the method's own test rule)."""
        m = self.method.member_for(self.run.members, np.asarray(w, dtype=np.float64))
        if m is None:
            raise UserError(f"{self.run.folder}: no member serves the preference {np.asarray(w).tolist()}")
        return m

    def _act(self, member: CoverageMember, obs: np.ndarray) -> np.ndarray:
        import torch

        from gim.morl.playback import actor_from_params

        name = member.name
        if name not in self._actors:
            self._actors[name] = actor_from_params(member.params, self.method.acting_objective(member, self.run.cfg))
        with torch.no_grad():
            return self._actors[name](torch.as_tensor(obs, dtype=torch.float32).reshape(1, -1)).numpy()[0]

    def eval(self, obs: np.ndarray, w: np.ndarray | None) -> np.ndarray:
        """The deterministic action for ``obs`` of the member serving ``w`` (the run's first test preference
        when ``w`` is None)."""
        from gim.morl.hddpg import decode_skill

        if w is None:
            w = np.asarray(self.run.test_preferences[0])
        member = self.member(w)
        if self.library is None:
            return self._act(member, obs)
        if self._left == 0:  # a decision: the member's output along the skill line
            choice = self._act(member, obs)
            self._skill = self.line[decode_skill(float(np.asarray(choice).reshape(-1)[0]), len(self.line))]
            self._left = self.skill_steps
        self._left -= 1
        return self.library.act(self._skill, obs)

    def reset_skill_clock(self) -> None:
        """The next :meth:`eval` is a decision (an episode starts)."""
        self._skill, self._left = None, 0

    def env(self) -> gym.Env:
        """The run's own env (its scenario, group and layout seed), restarting the skill clock at each reset."""
        from gim.envs import make_env

        return _ClockReset(make_env(self.run.cfg), self)


class _ClockReset(gym.Wrapper):
    def __init__(self, env: gym.Env, agent: CoverageSetAgent) -> None:
        super().__init__(env)
        self._agent = agent

    def reset(self, **kwargs):
        self._agent.reset_skill_clock()
        return self.env.reset(**kwargs)
