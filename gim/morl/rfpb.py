"""Robust fuzzy policy bootstrapping (RFPB, paper Algorithm 1).

The preference space is split into regions by triangular fuzzy sets on each
weight (default low / medium / high); a preference's region is the
combination of the highest-membership set of each weight.  Regions are
ordered along the simplex so that ``g(i-1)`` and ``g(i+1)`` are region
``g(i)``'s neighbours.  One steppingstone policy is kept per region, scored by
its robustness ``beta(pi) = mean - kappa * std`` of its last ``W`` scalarised
episode returns.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: The default fuzzy sets on a weight in [0, 1]: (left foot, peak, right foot).
FUZZY_SETS: tuple[tuple[str, tuple[float, float, float]], ...] = (
    ("low", (-0.5, 0.0, 0.5)),
    ("medium", (0.0, 0.5, 1.0)),
    ("high", (0.5, 1.0, 1.5)),
)

Region = tuple[int, ...]


def triangular(x: float, a: float, b: float, c: float) -> float:
    """Triangular fuzzy membership with feet ``a``, ``c`` and peak ``b``."""
    if x <= a or x >= c:
        return 1.0 if x == b else 0.0
    return (x - a) / (b - a) if x <= b else (c - x) / (c - b)


def memberships(weight: float, sets=FUZZY_SETS) -> np.ndarray:
    """Membership of one weight in every fuzzy set."""
    return np.array([triangular(float(weight), *abc) for _, abc in sets])


def fuzzy_membership(preference, sets=FUZZY_SETS) -> Region:
    """Algorithm 1's FuzzyMembership: the region (highest-membership set per weight; ties: the lower set)."""
    return tuple(int(np.argmax(memberships(w, sets))) for w in np.asarray(preference, dtype=float))


def region_name(region: Region, sets=FUZZY_SETS) -> str:
    return "[" + ", ".join(sets[i][0] for i in region) + "]"


def region_order(n_objectives: int, sets=FUZZY_SETS, resolution: int = 200) -> list[Region]:
    """Every region the simplex reaches, in order along it (for two objectives: by w1)."""
    if n_objectives == 2:
        seen: list[Region] = []
        for w1 in (np.arange(resolution) + 0.5) / resolution:  # midpoints: no exact ties
            g = fuzzy_membership([w1, 1.0 - w1], sets)
            if g not in seen:
                seen.append(g)
        return seen
    grid = np.random.default_rng(0).dirichlet(np.ones(n_objectives), size=5000)
    return sorted({fuzzy_membership(w, sets) for w in grid})


def robustness(returns: list[float] | np.ndarray, kappa: float = 1.0) -> float:
    """``beta = mean - kappa * std`` of a window of scalarised episode returns."""
    r = np.asarray(returns, dtype=np.float64)
    if r.size == 0:
        return -np.inf
    return float(r.mean() - kappa * r.std())


@dataclass
class Steppingstone:
    """A policy's parameters and its recent scalarised returns."""

    params: dict[str, Any]
    returns: list[float] = field(default_factory=list)
    window: int = 20
    kappa: float = 1.0

    @property
    def beta(self) -> float:
        return robustness(self.returns[-self.window :], self.kappa)


class PolicyStore:
    """``Pi``: the steppingstone policy of each preference region."""

    def __init__(self, n_objectives: int, sets=FUZZY_SETS) -> None:
        self.sets = sets
        self.order = region_order(n_objectives, sets)
        self.policies: dict[Region, Steppingstone] = {}

    def neighbours(self, g: Region) -> tuple[Region | None, Region | None]:
        """``g(i-1)`` and ``g(i+1)`` along the simplex (None past either end)."""
        i = self.order.index(g)
        before = self.order[i - 1] if i > 0 else None
        after = self.order[i + 1] if i + 1 < len(self.order) else None
        return before, after

    def region_of(self, preference) -> Region:
        """FuzzyMembership, snapped to the nearest ordered region at an exact tie between two sets."""
        g = fuzzy_membership(preference, self.sets)
        if g in self.order:
            return g
        return min(self.order, key=lambda r: sum(abs(a - b) for a, b in zip(r, g, strict=True)))

    def get(self, g: Region | None) -> Steppingstone | None:
        return None if g is None else self.policies.get(g)


def bootstrap(store: PolicyStore, p_t, p_prev, outgoing: Steppingstone | None) -> Steppingstone | None:
    """Algorithm 1 on a preference change ``p_prev -> p_t``; returns ``pi'`` (None = start afresh).

    ``outgoing`` is the policy that served ``p_prev`` (None at the very start).
    Project choice: the outgoing policy is stored first (lines 11-17), then
    ``pi'`` is chosen (lines 1-10).  In the pseudo-code's order a new
    preference in the outgoing policy's own region would ignore that policy
    (loading an older one, or starting afresh when the region was empty).
    """
    if p_prev is not None and outgoing is not None:
        g_j = store.region_of(p_prev)  # line 11
        stored = store.get(g_j)
        if stored is not None:  # lines 12-13
            store.policies[g_j] = max((stored, outgoing), key=lambda pi: pi.beta)
        else:  # lines 14-15
            store.policies[g_j] = outgoing  # line 17: stored in Pi
    g_i = store.region_of(p_t)  # line 1
    before, after = store.neighbours(g_i)
    own, prev_nb, next_nb = store.get(g_i), store.get(before), store.get(after)
    if own is not None:  # lines 2-3
        chosen = own
    elif prev_nb is not None and next_nb is not None:  # lines 4-5
        chosen = max((prev_nb, next_nb), key=lambda pi: pi.beta)
    elif prev_nb is None and next_nb is None:  # lines 6-7
        chosen = None
    else:  # lines 8-9
        chosen = prev_nb if prev_nb is not None else next_nb
    return chosen  # lines 18-22: theta' = theta(pi') or nothing
