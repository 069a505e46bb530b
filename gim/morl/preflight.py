"""What a phase-2 run checks and fixes before its first episode: the test preferences, the skill library, the
budget's block counts, the method's config, and a whole sweep's jobs before the first one runs."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
from omegaconf import DictConfig

from gim import runs
from gim.errors import UserError


def preference_schedule(cfg: DictConfig, n_objectives: int) -> list[np.ndarray]:
    """The test phase's preferences in order, validated (UserError, one line)."""
    prefs = [np.asarray(p, dtype=np.float64) for p in cfg.protocol.test_preferences]
    if not prefs:
        raise UserError("protocol.test_preferences is empty; give a list like [[0.66,0.34],[0.33,0.67]]")
    for i, p in enumerate(prefs):
        check_preference(p, n_objectives, cfg.scenario.name, f"test preference {i + 1}")
    return prefs


def check_preference(p: np.ndarray, n_objectives: int, scenario: str, what: str = "preference") -> np.ndarray:
    """A preference of ``n_objectives`` non-negative weights summing to 1 (UserError, one line)."""
    if p.shape != (n_objectives,):
        raise UserError(
            f"{what} {p.tolist()} has {p.size} weights; scenario '{scenario}' has {n_objectives} objectives"
        )
    if not np.isfinite(p).all() or (p < 0).any() or abs(p.sum() - 1.0) > 1e-6:
        raise UserError(f"{what} {p.tolist()} must be non-negative and sum to 1 (sums to {p.sum():g})")
    return p


def newest_library(runs_dir: str | Path) -> Path | None:
    """The most recently written skill library under ``runs_dir/skills``."""
    libs = sorted(Path(runs_dir).glob("skills/*/*/library/manifest.json"), key=lambda p: p.stat().st_mtime)
    return libs[-1].parent if libs else None


def resolve_library(cfg: DictConfig, device: str | None = None):
    """The skill library GIM-MORL uses: ``skills=PATH`` or the newest one (says which), on ``device`` (the
    driver's; ``compute.device`` when None)."""
    from gim.skills.library import SkillLibrary

    path = cfg.skills
    if path is None:
        path = newest_library(cfg.runs_dir)
        if path is None:
            raise UserError(
                f"no skill library under {cfg.runs_dir}/skills; make one with 'gim skills train' or pass skills=PATH"
            )
        print(f"using the newest skill library: {path}", file=sys.stderr)
    from gim.device import resolve_device

    return SkillLibrary.load(path).to(device if device is not None else resolve_device(cfg.compute))


def train_block_sizes(cfg: DictConfig) -> list[int]:
    """The training phase's blocks, the same for every method: ``episodes_per_preference`` each, the last shorter."""
    total, per = int(cfg.protocol.train_episodes), int(cfg.protocol.episodes_per_preference)
    n = math.ceil(total / per)
    return [min(per, total - b * per) for b in range(n)]


def protocol_counts(cfg: DictConfig) -> dict:
    """The protocol's counts a summary records, so that a report can tell two budgets of one name apart."""
    p = cfg.protocol
    keys = ("train_episodes", "episodes_per_preference", "eval_episodes", "test_episodes", "preference_step")
    return {k: p[k] for k in keys}


def check_requirements(cls) -> None:
    """Refuse a method whose optional packages are not installed (one line, before anything is written)."""
    from importlib.util import find_spec

    lacking = [p for p in cls.requires if find_spec(p) is None]
    if lacking:
        how = f"; install with {cls.install}" if cls.install else ""
        raise UserError(f"method={cls.name} needs {', '.join(lacking)}, which is not installed{how}")


def check_learner(cfg: DictConfig) -> None:
    """Refuse the actors' pre-tanh bound in phase 2 (one line): it is phase 1's (``skill_learning.ddpg``), and
    HDDPG's critic over the skills and TLO's autograd path do not compute it, so phase 2 keeps DDPG's loss."""
    from omegaconf import OmegaConf

    acting = OmegaConf.select(cfg, "method.acting", default=None)
    critic = OmegaConf.select(cfg, "method.critic", default=None)
    hddpg = "skill_steps" in cfg.method  # the atomic learners' critic is of (state, action): acting by it is offered
    by_critic = str(getattr(acting, "value", acting)) == "critic"
    if hddpg and by_critic and str(getattr(critic, "value", critic)) != "skills":
        raise UserError(
            "method.acting=critic needs the critic over the skills (method.critic=skills): a continuous critic "
            "has no best skill to act by; with method.critic=continuous set method.acting=actor"
        )
    penalty = OmegaConf.select(cfg, "method.ddpg.pre_tanh_penalty", default=0.0)
    if penalty:
        raise UserError(
            f"method.ddpg.pre_tanh_penalty={penalty:g}: the pre-tanh bound is phase 1's "
            "(skill_learning.ddpg.pre_tanh_penalty); phase 2's learners keep DDPG's loss (0)"
        )


def check_budget(cfg: DictConfig) -> None:
    """Refuse a protocol whose training blocks cannot serve every method's inner schedule (one line)."""
    from gim.morl.explorer import candidate_preferences

    p = cfg.protocol  # its counts are at least 1: gim.config.check_values refused the rest at composition
    step = float(p.preference_step)
    if not 0 < step <= 1:
        raise UserError(f"protocol.preference_step must be in (0, 1] (got {step:g})")
    blocks = len(train_block_sizes(cfg))
    arms = len(candidate_preferences(2, step))
    if blocks < 2 * arms:
        raise UserError(
            f"{blocks} training blocks ({p.train_episodes} episodes / {p.episodes_per_preference} per block) are too "
            f"few: the preference explorer has {arms} candidate preferences and needs at least {2 * arms} blocks "
            f"to choose; raise protocol.train_episodes or lower protocol.episodes_per_preference"
        )
    k, per = int(p.eval_episodes), int(p.episodes_per_preference)
    if k and k >= per:
        raise UserError(
            f"protocol.eval_episodes={k} leaves no learning episode in a block of {per} "
            f"(OLS's and TLO's value estimates are part of their training blocks); use at most {per - 1}"
        )
    thresholds = len(cfg.scenario.tlo_thresholds)
    if blocks < thresholds:
        raise UserError(
            f"{blocks} training blocks are fewer than TLO's {thresholds} thresholds on '{cfg.scenario.name}'"
        )


def validate(cfg: DictConfig, device: str | None = None):
    """Everything that can be checked before a run folder is made; returns (method class, env, library), the
    library on ``device``."""
    from gim.envs import make_env
    from gim.morl.methods import method_class

    cls = method_class(cfg.method.name)
    check_requirements(cls)
    check_budget(cfg)
    check_learner(cfg)
    env = make_env(cfg)
    try:
        n_objectives = env.unwrapped.reward_space.shape[0]
        preference_schedule(cfg, n_objectives)
        ref = list(cfg.scenario.hv_reference)
        if len(ref) != n_objectives:
            raise UserError(
                f"scenario.hv_reference has {len(ref)} values for {cfg.scenario.name}'s {n_objectives} objectives"
                " (the front's hypervolume needs one reference value per objective)"
            )
        library = None
        if cls.uses_skills:
            library = resolve_library(cfg, device)
            library.check_spaces(env.observation_space, env.action_space)
    except Exception:
        env.close()
        raise
    return cls, env, library


def sweep_preflight():
    """What a ``gim morl run`` job checks at its start, for a sweep's every job before the first runs (without
    building an env): the runs folder, the budget against the method's schedule, the skill library (each path
    loaded once)."""
    from gim.morl.methods import method_class

    loaded: dict = {}  # what was checked already: runs folders, skill libraries

    def check(cfg: DictConfig) -> None:
        if ("runs_dir", str(cfg.runs_dir)) not in loaded:
            runs.check_writable(cfg.runs_dir)
            loaded[("runs_dir", str(cfg.runs_dir))] = True
        cls = method_class(cfg.method.name)
        check_requirements(cls)
        check_budget(cfg)
        check_learner(cfg)
        if cls.uses_skills and cfg.skills is not None and "${" not in str(cfg.skills):
            key = str(cfg.skills)
            if key not in loaded:
                from gim.skills.library import SkillLibrary

                loaded[key] = SkillLibrary.load(key)

    return check
