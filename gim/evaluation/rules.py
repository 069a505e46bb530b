"""The rules a run played by, and where they differ from the paper's (one line per rule in the report's header).

Counts (seeds, episodes, cycles) are scaled by the budget and are not rules;
the rules below change what a method does or what world it meets.  Every
phase-2 run writes its rules into ``summary.json`` (:func:`rules_of`).
"""

from __future__ import annotations

from typing import Any

# rule -> (the paper's value, how to say a different value)
PAPER_RULES: dict[str, tuple[Any, str]] = {
    "relabel_replay": (
        False,
        "every learner keeps its replay buffer across preference blocks, rewards relabelled with the preference "
        "served now (Algorithm 2 empties it at every block)",
    ),
    "atomic_train_freq": (
        1,
        "IM-MORL, OLS and TLO make one gradient step per {value} control steps, as HDDPG makes one per skill "
        "(the paper's DDPG: one per step)",
    ),
    "test_learning": (
        True,
        "test preferences are served without learning (the project's reading of the paper: online learning)",
    ),
    "nonstationary_every": (
        100,
        "in the non-stationary group 25 % of the objects move every {value} episodes (paper: every 100)",
    ),
}


def rules_of(cfg) -> dict[str, Any]:
    """The rules of a phase-2 run's config."""
    return {
        "relabel_replay": bool(cfg.protocol.relabel_replay),
        "atomic_train_freq": int(cfg.budget.atomic_train_freq),
        "test_learning": bool(cfg.protocol.test_learning),
        "nonstationary_every": int(cfg.env.nonstationary.every_episodes),
    }


def rule_differences(runs_rules: list[dict[str, Any]]) -> list[str]:
    """One line per rule on which any run differs from the paper (several values: each named)."""
    out = []
    for rule, (paper, text) in PAPER_RULES.items():
        values = sorted({r[rule] for r in runs_rules if rule in r and r[rule] != paper}, key=str)
        if values:
            out.append(text.format(value=", ".join(map(str, values))))
    return out
