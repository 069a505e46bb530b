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

from gim.morl.methods.base import Method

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


def optimistic_linear_support(
    solve: Callable[[np.ndarray], np.ndarray],
    epsilon: float = 1e-6,
    max_iterations: int = 100,
) -> tuple[list[np.ndarray], list[tuple[np.ndarray, np.ndarray]]]:
    """OLS with a solver ``solve(w) -> value vector``; returns (partial CCS, [(weight, value), ...])."""
    S: list[np.ndarray] = []
    searched: list[tuple[np.ndarray, float]] = []
    history: list[tuple[np.ndarray, np.ndarray]] = []
    counter = itertools.count()
    queue: list[tuple[float, int, tuple[float, ...]]] = []
    for w in (np.array([1.0, 0.0]), np.array([0.0, 1.0])):
        heapq.heappush(queue, (-np.inf, next(counter), tuple(w)))
    for _ in range(max_iterations):
        if not queue:
            break
        _, _, wt = heapq.heappop(queue)
        w = np.array(wt)
        v = np.asarray(solve(w), dtype=np.float64)
        history.append((w, v))
        if float(np.dot(w, v)) > scalarised_max(S, w) + epsilon or not S:
            S = [s for s in S if not np.allclose(s, v)] + [v]
        searched.append((w, scalarised_max(S, w)))
        queue = []
        for c in corner_weights(S):
            if any(np.allclose(c, ws) for ws, _ in searched):
                continue
            delta = max_possible_improvement(c, S, searched)
            if delta > epsilon:
                heapq.heappush(queue, (-delta, next(counter), tuple(c)))
    return S, history


class OLS(Method):
    """OLS on a robot scenario: one DDPG policy per corner weight, served by ``max w . V`` in testing."""

    name = "ols"

    def __init__(self, cfg, env, seed, library=None) -> None:
        from gim.morl.methods.scalar_agent import ScalarAgent

        super().__init__(cfg, env, seed, library)
        self.agent = ScalarAgent(cfg, self.recorder, seed)
        m = cfg.method
        self.epsilon = float(m.epsilon)
        self.eval_episodes = int(cfg.protocol.eval_episodes)
        self.members: list[dict[str, Any]] = []  # {"weight", "value", "params"}
        self.searched: list[tuple[np.ndarray, float]] = []
        self.queue: list[tuple[float, tuple[float, ...]]] = [(-np.inf, (1.0, 0.0)), (-np.inf, (0.0, 1.0))]

    def n_train_blocks(self) -> int:
        p = self.cfg.protocol
        per = int(p.episodes_per_preference) + self.eval_episodes
        return max(1, int(p.train_episodes) // per)

    def _S(self) -> list[np.ndarray]:
        return [np.asarray(m["value"]) for m in self.members]

    def train_block(self, block: int):
        if not self.queue:  # converged within epsilon: the rest of the budget is not needed
            return np.array([0.5, 0.5]), []
        self.queue.sort()
        _, wt = self.queue.pop(0)
        w = np.array(wt)
        closest = min(self.members, key=lambda m: np.abs(np.asarray(m["weight"]) - w).sum(), default=None)
        self.agent.start(w, closest["params"] if closest else None, (self.seed, 1, block))
        records = self.agent.learn(int(self.cfg.protocol.episodes_per_preference))
        evals = self.agent.evaluate(self.eval_episodes)
        v = np.mean([r.vector_return for r in evals], axis=0)
        S = self._S()
        if not S or float(np.dot(w, v)) > scalarised_max(S, w) + self.epsilon:
            self.members.append({"weight": w.tolist(), "value": v.tolist(), "params": self.agent.params()})
        S = self._S()
        self.searched.append((w, scalarised_max(S, w)))
        self.queue = []
        for c in corner_weights(S):
            if any(np.allclose(c, ws) for ws, _ in self.searched):
                continue
            delta = max_possible_improvement(c, S, self.searched)
            if delta > self.epsilon:
                self.queue.append((-delta, tuple(c)))
        return w, records + evals

    def best_member(self, preference: np.ndarray) -> dict[str, Any]:
        return max(self.members, key=lambda m: float(np.dot(preference, m["value"])))

    def test_block(self, preference, episodes, block):
        m = self.best_member(np.asarray(preference))
        self.agent.start(np.asarray(preference), m["params"], (self.seed, 2, block))
        if bool(self.cfg.method.online_learning):
            return self.agent.learn(int(episodes))
        return self.agent.evaluate(int(episodes))

    def save(self, folder: Path) -> None:
        from safetensors.torch import save_file

        folder.mkdir(parents=True, exist_ok=True)
        tensors = {f"m{i}/{k}": v.contiguous() for i, m in enumerate(self.members) for k, v in m["params"].items()}
        if tensors:
            save_file(tensors, str(folder / "policies.safetensors"))
        meta = {
            "members": [{"weight": m["weight"], "value": m["value"]} for m in self.members],
            "searched": [[w.tolist(), u] for w, u in self.searched],
            "queue": [[d, list(w)] for d, w in self.queue],
        }
        (folder / "method.json").write_text(json.dumps(meta))

    def load(self, folder: Path) -> None:
        from safetensors.torch import load_file

        meta = json.loads((folder / "method.json").read_text())
        f = folder / "policies.safetensors"
        tensors = load_file(str(f)) if f.is_file() else {}
        self.members = []
        for i, m in enumerate(meta["members"]):
            params = {k.split("/", 1)[1]: v for k, v in tensors.items() if k.split("/", 1)[0] == f"m{i}"}
            self.members.append({"weight": m["weight"], "value": m["value"], "params": params})
        self.searched = [(np.array(w), float(u)) for w, u in meta["searched"]]
        self.queue = [(float(d), tuple(w)) for d, w in meta["queue"]]

    def coverage_set(self) -> list[dict[str, Any]]:
        return [
            {
                "name": f"w1={m['weight'][0]:.3f}",
                "params": {k: v for k, v in m["params"].items() if k.startswith("actor.")},
                "meta": {"region": m["weight"], "weight": m["weight"], "value": m["value"]},
            }
            for m in self.members
        ]

    def close(self) -> None:
        self.agent.close()
