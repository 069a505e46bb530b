"""The rules a run played by, and where they differ from the paper's (one line per rule in the report's header).

Counts (seeds, episodes, cycles) are scaled by the budget and are not rules;
the rules below change what a method does or what world it meets.  Every
phase-2 run writes its rules into ``summary.json`` (:func:`rules_of`).
``RULES_VERSION`` counts the project's changes of the comparison's rules; a
run recorded under an older version is named as such in the report
(:func:`older_rules`), never presented as current.

Version 2 (this one): every learner makes one gradient step per control step
(HDDPG: ``skill_steps`` per decision); OLS's and TLO's value-estimate
episodes are part of their training blocks; online test learning keeps what
it learned by one rule per kind of method (OLS, TLO included); a
bootstrapped RFPB policy starts an empty returns window; a block's last
transition is stored; layouts move every ``protocol.blocks_between_moves``
training blocks.
"""

from __future__ import annotations

from typing import Any

RULES_VERSION = 2

# rule -> (the paper's value, how to say a different value)
PAPER_RULES: dict[str, tuple[Any, str]] = {
    "relabel_replay": (
        False,
        "every learner keeps its replay buffer across preference blocks, rewards relabelled with the preference "
        "served now (Algorithm 2 empties it at every block)",
    ),
    "updates_per_control_step": (
        1.0,
        "the learners make {value} gradient steps per control step (the paper's DDPG: one per step)",
    ),
    "test_learning": (
        "rfpb",
        "test learning: {value} (the paper: the RFPB methods learn online in testing, OLS and TLO serve their "
        "coverage set)",
    ),
    "blocks_between_moves": (
        4.0,
        "in the non-stationary group objects move every {value} training blocks (paper: 100 / 25 = 4)",
    ),
    "hddpg_critic": (
        "continuous",
        "GIM-MORL's HDDPG critic: {value} (Algorithm 2: Q of the actor's continuous output; 'skills' is the paper's "
        "TD error with the max over skills)",
    ),
    "hddpg_acting": (
        "actor",
        "GIM-MORL's HDDPG chooses skills by its {value} (Algorithm 2: the actor's output plus noise; 'critic': the "
        "critic's best skill plus the same noise)",
    ),
    "atomic_acting": (
        "actor",
        "IM-MORL, OLS and TLO choose their wheel controls by their {value} (the paper's DDPG: the actor's output "
        "plus noise; 'critic': the critic's best of the actor's action and the grid {{-1, 0, 1}}^4, plus the same "
        "noise)",
    ),
    "skill_order": ("paper", "GIM-MORL's skill line: {value} order (the paper's table order: 'paper')"),
    # recorded by runs under rules version 1 only (kept so that such runs are described as what they were)
    "atomic_train_freq": (
        1,
        "IM-MORL, OLS and TLO make one gradient step per {value} control steps (the paper's DDPG: one per step)",
    ),
    "nonstationary_every": (
        100,
        "in the non-stationary group 25 % of the objects move every {value} episodes (paper: every 100)",
    ),
}

TEST_LEARNING = {
    True: "every method learns online and keeps what it learned by its own rule (RFPB: Algorithm 1's robustness; "
    "OLS, TLO: the adapted member replaces its source when its test returns reach the source's estimate), the "
    "project's rule",
    False: "no method learns in testing (each serves its coverage set deterministically)",
}


def updates_per_control_step(cfg) -> float:
    """Gradient steps per control step of the run's learner (HDDPG: per decision of ``skill_steps`` steps; CAPQL:
    ``gradient_updates`` per control step; 0 for a method without a learner)."""
    ddpg = cfg.method.get("ddpg")
    if ddpg is None:
        return float(cfg.method.get("gradient_updates", 0) or 0)
    steps_per_action = int(cfg.method.get("skill_steps", 1) or 1)
    return float(int(ddpg.gradient_steps)) / (int(ddpg.train_freq) * steps_per_action)


def rules_of(cfg) -> dict[str, Any]:
    """The rules of a phase-2 run's config."""
    acting = "hddpg_acting" if "skill_steps" in cfg.method else "atomic_acting"  # HDDPG's skills or wheel controls
    return {
        "rules_version": RULES_VERSION,
        "relabel_replay": bool(cfg.protocol.relabel_replay),
        "updates_per_control_step": updates_per_control_step(cfg),
        "test_learning": TEST_LEARNING[bool(cfg.protocol.test_learning)],
        "blocks_between_moves": float(cfg.env.nonstationary.every_episodes) / int(cfg.protocol.episodes_per_preference),
        **{
            rule: str(getattr(cfg.method[key], "value", cfg.method[key]))
            for rule, key in (("hddpg_critic", "critic"), (acting, "acting"), ("skill_order", "skill_order"))
            if key in cfg.method
        },
    }


def older_rules(runs_rules: list[dict[str, Any]]) -> int:
    """How many runs were recorded under an older rules version than :data:`RULES_VERSION`."""
    return sum(int(r.get("rules_version", 1)) < RULES_VERSION for r in runs_rules if isinstance(r, dict))


def rule_differences(runs_rules: list[dict[str, Any]]) -> list[str]:
    """One line per rule on which any run differs from the paper (several values: each named)."""
    out = []
    for rule, (paper, text) in PAPER_RULES.items():
        values = sorted(
            {r[rule] for r in runs_rules if isinstance(r, dict) and rule in r and r[rule] != paper}, key=str
        )
        if rule == "updates_per_control_step":
            values = [v for v in values if v != 0.0]  # a floor has no learner
        if values:
            out.append(text.format(value=", ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in values)))
    return out
