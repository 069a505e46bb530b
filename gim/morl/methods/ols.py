"""Optimistic linear support (OLS; Roijers, Whiteson, Oliehoek 2014).

The outer loop is solver-agnostic: it keeps a partial convex coverage set
``S`` of value vectors and a queue of corner weights ordered by their maximum
possible improvement; it pops the best corner weight, asks a single-objective
solver for a policy and its value vector at that weight, and adds the vector
if it improves ``S`` there.  It stops when no corner weight can improve by
more than ``epsilon``, or at the budget.  Corner weights of a two-objective
``S`` are computed exactly (the upper envelope of the lines ``w . V``); the
optimistic bound is SciPy's ``linprog``: ``max_v w . v`` subject to
``w_j . v <= u_j`` at every weight already searched.

For the robot scenarios the solver is an SB3 DDPG on the scalarised reward,
warm-started from the closest solved weight, and a value vector is the mean
vector return of evaluation episodes.
"""

from __future__ import annotations

import heapq
import itertools
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import linprog

from gim.morl.coverage_set import CoverageMember
from gim.morl.critic_acting import CriticActing, acting_metrics
from gim.morl.methods.base import TEST_STREAM, TRAIN_STREAM, Method, best_by_value, serve_and_adapt

TOL = 1e-9


def scalarised_max(S: list[np.ndarray], w: np.ndarray) -> float:
    """``max_{V in S} w . V`` (-inf for an empty S)."""
    return max((float(np.dot(w, v)) for v in S), default=-np.inf)


def corner_weights(S: list[np.ndarray]) -> list[np.ndarray]:
    """Corner weights of a two-objective partial CCS: the simplex's ends and the envelope's kinks."""
    ends = [np.array([1.0, 0.0]), np.array([0.0, 1.0])]
    corners: list[np.ndarray] = []
    for a, b in itertools.combinations(S, 2):
        # w1 * a1 + (1 - w1) * a2 = w1 * b1 + (1 - w1) * b2
        denom = (a[0] - a[1]) - (b[0] - b[1])
        if abs(denom) < TOL:
            continue
        w1 = (b[1] - a[1]) / denom
        if not (TOL < w1 < 1 - TOL):
            continue
        w = np.array([w1, 1.0 - w1])
        if float(np.dot(w, a)) >= scalarised_max(S, w) - 1e-7:  # on the upper envelope
            corners.append(w)
    out: list[np.ndarray] = []
    for w in sorted(ends + corners, key=lambda w: w[0]):
        if not any(np.allclose(w, o, atol=1e-9) for o in out):
            out.append(w)
    return out


def max_possible_improvement(w: np.ndarray, S: list[np.ndarray], searched: list[tuple[np.ndarray, float]]) -> float:
    """OLS's priority: the optimistic value at ``w`` (an LP over the searched weights) minus ``S``'s value there."""
    if not searched:
        return np.inf
    A = np.array([wj for wj, _ in searched])
    b = np.array([uj for _, uj in searched])
    res = linprog(-np.asarray(w), A_ub=A, b_ub=b, bounds=[(None, None)] * len(w), method="highs")
    if res.status == 3:  # unbounded: nothing searched constrains this direction yet
        return np.inf
    if not res.success:
        return 0.0
    return float(-res.fun - scalarised_max(S, w))


class CornerSearch:
    """OLS's outer loop, one solved weight at a time (what :func:`optimistic_linear_support` runs to the end).

    ``next_weight()`` pops the corner weight of largest maximum possible
    improvement (the simplex's ends first; None once none can improve by more
    than ``epsilon``); ``add(w, v, payload)`` adds a solved weight's value
    vector, keeping it when it improves ``S`` at ``w``; ``replace(i, v,
    payload)`` puts a re-measured value in member ``i`` (OLS with reuse) and
    searches the corners again.  Members are dicts with ``weight``, ``value``
    and the caller's ``payload``.
    """

    def __init__(self, epsilon: float = 1e-6) -> None:
        self.epsilon = float(epsilon)
        self.members: list[dict[str, Any]] = []
        self.searched: list[tuple[np.ndarray, float]] = []
        self._counter = itertools.count()
        self.queue: list[tuple[float, int, tuple[float, ...]]] = []
        for w in ((1.0, 0.0), (0.0, 1.0)):
            heapq.heappush(self.queue, (-np.inf, next(self._counter), w))

    @property
    def S(self) -> list[np.ndarray]:
        return [np.asarray(m["value"], dtype=np.float64) for m in self.members]

    def next_weight(self) -> np.ndarray | None:
        if not self.queue:
            return None
        return np.array(heapq.heappop(self.queue)[2])

    def add(self, w: np.ndarray, v: np.ndarray, payload: Any = None) -> bool:
        """A solved corner weight; True when ``v`` joined ``S``."""
        w, v = np.asarray(w, dtype=np.float64), np.asarray(v, dtype=np.float64)
        S = self.S
        joined = not S or float(np.dot(w, v)) > scalarised_max(S, w) + self.epsilon
        if joined:
            self.members = [m for m in self.members if not np.allclose(m["value"], v)]
            self.members.append({"weight": w.tolist(), "value": v.tolist(), "payload": payload})
        self.searched.append((w, scalarised_max(self.S, w)))
        self._requeue()
        return joined

    def replace(self, i: int, v: np.ndarray, payload: Any = None) -> None:
        """Member ``i`` retrained at its weight with its value measured again; the corners are searched again."""
        self.members[i] = {**self.members[i], "value": np.asarray(v, dtype=np.float64).tolist(), "payload": payload}
        S = self.S
        self.searched = [(w, scalarised_max(S, w)) for w, _ in self.searched]
        self._requeue()

    def _requeue(self) -> None:
        S = self.S
        self.queue = []
        for c in corner_weights(S):
            if any(np.allclose(c, ws) for ws, _ in self.searched):
                continue
            delta = max_possible_improvement(c, S, self.searched)
            if delta > self.epsilon:
                heapq.heappush(self.queue, (-delta, next(self._counter), tuple(c)))

    def state_dict(self) -> dict:
        """JSON-able state without the payloads (the caller saves those per member)."""
        return {
            "members": [{"weight": m["weight"], "value": m["value"]} for m in self.members],
            "searched": [[w.tolist(), u] for w, u in self.searched],
            "queue": [[d, c, list(w)] for d, c, w in sorted(self.queue)],
        }

    def load_state_dict(self, state: dict, payloads: list[Any]) -> None:
        self.members = [{**m, "payload": p} for m, p in zip(state["members"], payloads, strict=True)]
        self.searched = [(np.array(w), float(u)) for w, u in state["searched"]]
        self.queue = [(float(d), int(c), tuple(w)) for d, c, w in state["queue"]]
        heapq.heapify(self.queue)
        self._counter = itertools.count(max((c for _, c, _ in self.queue), default=0) + 1)


def optimistic_linear_support(
    solve: Callable[[np.ndarray], np.ndarray],
    epsilon: float = 1e-6,
    max_iterations: int = 100,
) -> tuple[list[np.ndarray], list[tuple[np.ndarray, np.ndarray]]]:
    """OLS with a solver ``solve(w) -> value vector``; returns (partial CCS, [(weight, value), ...])."""
    search = CornerSearch(epsilon)
    history: list[tuple[np.ndarray, np.ndarray]] = []
    for _ in range(max_iterations):
        w = search.next_weight()
        if w is None:
            break
        v = np.asarray(solve(w), dtype=np.float64)
        history.append((w, v))
        search.add(w, v)
    return search.S, history


class OLS(Method):
    """OLS on a robot scenario: one DDPG policy per corner weight, served by ``max w . V`` in testing.

    Every training block solves one weight for the block's episodes, warm-
    started from the closest solved weight, and measures its value vector on
    ``protocol.eval_episodes`` deterministic episodes at the block's end (part of the block: every method
    plays the same training episodes).  Once no
    corner weight can improve by more than ``epsilon`` (the search has
    converged) the remaining blocks are not left unused: OLS with reuse
    retrains the members in turn at their own weights, warm-started from
    themselves, puts their re-measured value vectors in ``S`` and searches the
    corners again, so a changed value can open new corner weights.
    """

    name = "ols"

    def __init__(self, cfg, env, seed, library=None, device=None) -> None:
        from gim.morl.methods.scalar_agent import ScalarAgent

        super().__init__(cfg, env, seed, library, device)
        self.agent = ScalarAgent(cfg, self.recorder, seed, self.device)
        self.eval_episodes = int(cfg.protocol.eval_episodes)
        self.search = CornerSearch(float(cfg.method.epsilon))
        self.reuses = 0  # members retrained after convergence so far
        self.log: list[dict[str, Any]] = []

    @property
    def members(self) -> list[dict[str, Any]]:
        return self.search.members

    def train_block(self, block: int, episodes: int):
        w = self.search.next_weight()
        if w is not None:  # the corner search
            closest = min(self.members, key=lambda m: np.abs(np.asarray(m["weight"]) - w).sum(), default=None)
            start, kind, i = (closest["payload"] if closest else None), "corner", -1
        else:  # converged: retrain a member at its own weight (OLS with reuse)
            i = self.reuses % len(self.members)
            self.reuses += 1
            w = np.asarray(self.members[i]["weight"], dtype=np.float64)
            start, kind = self.members[i]["payload"], "reuse"
        self.agent.start(w, start, (self.seed, TRAIN_STREAM, block))
        records, v = self.agent.learn_and_estimate(int(episodes), self.eval_episodes)
        if kind == "corner":
            joined = self.search.add(w, v, self.agent.params())
        else:
            self.search.replace(i, v, self.agent.params())
            joined = True
        self.log.append({"block": block, "kind": kind, "w1": float(w[0]), "value": v.tolist(), "kept": joined})
        return w, records

    def best_member(self, preference: np.ndarray) -> dict[str, Any]:
        return best_by_value(self.members, preference)

    def test_block(self, preference, episodes, block):
        """Serve the member of largest ``w . V``; with online test learning it adapts, and the adapted policy
        replaces that member (its value: the block's mean vector return) when its test returns under ``w``
        reach the member's estimate (:func:`gim.morl.methods.base.keeps_adapted`)."""
        w = np.asarray(preference, dtype=np.float64)
        m = self.best_member(w)
        learning = bool(self.cfg.protocol.test_learning)
        records, kept = serve_and_adapt(
            self.agent, w, m["payload"], m["value"], (self.seed, TEST_STREAM, block), episodes, learning
        )
        if not learning:
            return records
        if kept is not None:
            i = next(j for j, x in enumerate(self.members) if x is m)
            self.search.replace(i, kept, self.agent.params())
        self.log.append({"block": block, "kind": "test", "w1": float(w[0]), "kept": kept is not None})
        return records

    def save(self, folder: Path) -> None:
        from gim.checkpoint import save_policies

        folder.mkdir(parents=True, exist_ok=True)
        save_policies(folder, {f"m{i}": m["payload"] for i, m in enumerate(self.members)})
        meta = {"search": self.search.state_dict(), "reuses": self.reuses, "log": self.log}
        (folder / "method.json").write_text(json.dumps(meta))
        self.agent.save_replay(folder)

    def load(self, folder: Path) -> None:
        from gim.checkpoint import load_policies

        meta = json.loads((folder / "method.json").read_text())
        policies = load_policies(folder)
        payloads = [policies.get(f"m{i}", {}) for i in range(len(meta["search"]["members"]))]
        self.search.load_state_dict(meta["search"], payloads)
        self.reuses, self.log = int(meta["reuses"]), meta["log"]
        self.agent.load_replay(folder)

    def run_metrics(self) -> dict[str, float]:
        return acting_metrics(self.agent.model)

    def coverage_set(self) -> list[CoverageMember]:
        """One member per corner weight; acting by the critic, each keeps its critic too (it is the policy)."""
        kept = ("actor.", "critic.qf0.") if isinstance(self.agent.model, CriticActing) else ("actor.",)
        return [
            CoverageMember(
                name=f"w1={m['weight'][0]:.3f}",
                params={k: v for k, v in m["payload"].items() if k.startswith(kept)},
                region=m["weight"],
                weight=m["weight"],
                value=m["value"],
            )
            for m in self.members
        ]

    def close(self) -> None:
        self.agent.close()
