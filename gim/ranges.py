"""The range of every numeric config key: checked when a config is composed, before anything runs.

Every number of a composed config must be finite, and every numeric key must match a pattern of
:data:`RANGES` (``tests/test_bad_input.py`` checks that every key of every method, scenario and sampler has
one, so a new key without a range fails the suite).  Patterns are :mod:`fnmatch` globs over dotted keys; a
list's elements are checked one by one (``key[]``).  A refusal is one line (``UserError``).
"""

from __future__ import annotations

import math
from fnmatch import fnmatchcase
from typing import Any

from gim.errors import UserError

#: range name -> (test, the phrase of the refusal)
KINDS: dict[str, tuple[Any, str]] = {
    "count1": (lambda v: v >= 1, "must be at least 1"),
    "count0": (lambda v: v >= 0, "must be at least 0"),
    "positive": (lambda v: v > 0, "must be positive"),
    "non_negative": (lambda v: v >= 0, "must be at least 0"),
    "non_positive": (lambda v: v <= 0, "must be at most 0 (a penalty)"),
    "fraction": (lambda v: 0 <= v <= 1, "must be in [0, 1]"),
    "open_fraction": (lambda v: 0 < v <= 1, "must be in (0, 1]"),
    "below_one": (lambda v: 0 <= v < 1, "must be in [0, 1)"),
    "angle": (lambda v: 0 < v < 180, "must be in (0, 180) degrees"),
    # CAPQL's weight sampler: beyond 45 degrees of the equal weight a two-objective weight turns negative
    "half_right_angle": (lambda v: 0 < v <= 45, "must be in (0, 45] degrees"),
    "finite": (lambda v: True, "must be finite"),
}

_DDPG = {
    "batch_size": "count1",
    "buffer_size": "count1",
    "gamma": "fraction",
    "gradient_steps": "count1",
    "learning_rate": "positive",
    "learning_starts": "count0",
    "net_arch[]": "count1",
    "ou_dt": "positive",
    "ou_sigma": "non_negative",
    "ou_theta": "non_negative",
    "pre_tanh_penalty": "non_negative",
    "tau": "open_fraction",
    "train_freq": "count1",
}
_COMPETENCE = {  # GIME's sampler and the preference explorer: a predictor and a Q-learner over bins
    "bins": "count1",
    "dropout": "below_one",
    "epochs": "count1",
    "epsilon": "fraction",
    "lr": "positive",
    "q_alpha": "open_fraction",
    "q_gamma": "below_one",
    "q_init": "finite",
}
_DRIFT = {
    "adwin_clock": "count1",
    "adwin_delta": "open_fraction",
    "grace_period": "count0",
    "min_window": "count1",
    "ph_delta": "non_negative",
    "ph_threshold": "positive",
    "recheck": "count1",
}

#: dotted-key glob -> range name (first match wins)
RANGES: dict[str, str] = {
    "seed": "count0",
    "budget.bench_steps": "count1",
    "budget.seeds": "count1",
    "budget.net_arch[]": "count1",
    "env.arena.*": "positive",
    "env.camera.fov_deg": "angle",
    "env.camera.size": "count1",
    "env.camera.*": "positive",
    "env.nonstationary.every_episodes": "count1",
    "env.nonstationary.fraction": "open_fraction",
    "env.robot.*": "positive",
    "env.sensors.*": "positive",
    "env.sim.episode_steps": "count1",
    "env.sim.substeps": "count1",
    "env.sim.*": "positive",
    "lifelong.appear_episode": "count0",
    "lifelong.max_episodes": "count1",
    **{f"lifelong.drift.{k}": v for k, v in _DRIFT.items()},
    **{f"method.drift.{k}": v for k, v in _DRIFT.items()},
    **{f"method.ddpg.{k}": v for k, v in _DDPG.items()},
    **{f"skill_learning.ddpg.{k}": v for k, v in _DDPG.items()},
    **{f"method.explorer.{k}": v for k, v in _COMPETENCE.items()},
    **{f"sampler.{k}": v for k, v in _COMPETENCE.items()},
    # CAPQL (the reference method): its own keys beside the DDPG ones
    **{f"method.{k}": v for k, v in _DDPG.items() if k not in ("train_freq", "gradient_steps", "ou_dt")},
    "method.alpha": "non_negative",
    "method.gradient_updates": "count1",
    "method.num_q_nets": "count1",
    "method.weight_angle_deg": "half_right_angle",
    "method.c": "non_negative",
    "method.epsilon": "non_negative",
    "method.kappa": "non_negative",
    "method.noise_bins": "non_negative",
    "method.skill_steps": "count1",
    "method.window": "count1",
    "protocol.blocks_between_moves": "count1",
    "protocol.episodes_per_preference": "count1",
    "protocol.eval_episodes": "count0",
    "protocol.preference_step": "open_fraction",
    "protocol.test_episodes": "count1",
    "protocol.train_episodes": "count1",
    "protocol.test_preferences[]": "fraction",
    "scenario.*_probability": "fraction",
    "scenario.*_radius": "positive",
    "scenario.*_half_size": "positive",
    "scenario.*_penalty": "non_positive",
    "scenario.victim_reward": "non_negative",
    "scenario.enemies": "count0",
    "scenario.fires": "count0",
    "scenario.gems": "count0",
    "scenario.gold": "count0",
    "scenario.victims": "count0",
    "scenario.treasures": "count0",
    "scenario.tlo_objective": "count0",
    "scenario.hv_reference[]": "finite",
    "scenario.tlo_thresholds[]": "finite",
    "scenario.treasure_values[]": "finite",
    "skill_learning.cycles": "count1",
    "skill_learning.episodes_per_cycle": "count1",
    "skill_learning.eval_episodes": "count1",
    "skill_learning.last_cycles": "count1",
    "skill_learning.tau": "positive",
}


def range_of(key: str) -> str | None:
    """The range name of a dotted key (``key[]`` for a list's elements), or None when no pattern matches."""
    return next((kind for pattern, kind in RANGES.items() if fnmatchcase(key, pattern)), None)


def numeric_leaves(node: Any, prefix: str = ""):
    """``(key, value)`` for every number of a plain config container (lists of numbers as ``key[]``, nested
    lists flattened); booleans are not numbers here."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield from numeric_leaves(v, f"{prefix}{k}.")
    elif isinstance(node, list | tuple):
        for v in node:
            if isinstance(v, list | tuple):
                yield from numeric_leaves(v, prefix)
            elif _is_number(v):
                yield prefix[:-1] + "[]", v
    elif _is_number(node):
        yield prefix[:-1], node


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _show(v: Any) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)


def check_ranges(container: dict) -> None:
    """Refuse the first number that is not finite or out of its key's range (UserError, one line).  Shallower
    keys first: an interpolated key (``method.ddpg.gradient_steps: ${method.skill_steps}``) sits deeper than its
    source, so the refusal names the key the user set."""
    for key, value in sorted(numeric_leaves(container), key=lambda kv: kv[0].count(".")):
        name = key[:-2] if key.endswith("[]") else key
        if isinstance(value, float) and not math.isfinite(value):
            raise UserError(f"{name} must be finite (got {_show(value)})")
        kind = range_of(key)
        if kind is None:
            continue  # a key with no range yet (the suite refuses that); finite is all that is known
        ok, phrase = KINDS[kind]
        if not ok(value):
            where = " (each element)" if key.endswith("[]") else ""
            raise UserError(f"{name}{where} {phrase} (got {_show(value)})")
