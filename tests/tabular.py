"""Exact tabular solvers for small deterministic discrete MOMDPs: the test oracles of OLS and of TLO's ordering.

``tabular_model`` reads a deterministic model out of an env whose state can
be set (MO-Gymnasium's deep-sea-treasure: ``current_state``); the solvers
then run value iteration on it to convergence.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


def tabular_model(env, states: list[tuple[int, ...]], n_actions: int):
    """Deterministic model ``{(s, a): (s', vector reward, terminal)}`` read by setting the env's state."""
    u = env.unwrapped
    model = {}
    for s in states:
        for a in range(n_actions):
            u.current_state = np.array(s, dtype=np.int32)
            obs, r, term, _, _ = u.step(a)
            model[(s, a)] = (tuple(int(x) for x in u.current_state), np.asarray(r, dtype=np.float64), bool(term))
    return model


def lexicographic_value_iteration(
    model, states, n_actions: int, weights: np.ndarray, iterations: int = 500, tol: float = 1e-9
) -> dict:
    """Greedy policy for ``w . r`` (gamma = 1), ties broken by the fewest steps; returns state -> action."""
    w = np.asarray(weights, dtype=np.float64)
    value = {s: (0.0, 0.0) for s in states}
    for _ in range(iterations):
        changed = False
        for s in states:
            best = None
            for a in range(n_actions):
                s2, r, term = model[(s, a)]
                cont = (0.0, 0.0) if term else value[s2]
                q = (float(w @ r) + cont[0], -1.0 + cont[1])
                if best is None or q[0] > best[0] + tol or (abs(q[0] - best[0]) <= tol and q[1] > best[1]):
                    best = q
            if abs(best[0] - value[s][0]) > tol or abs(best[1] - value[s][1]) > tol:
                changed = True
            value[s] = best
        if not changed:
            break
    policy = {}
    for s in states:
        qs = []
        for a in range(n_actions):
            s2, r, term = model[(s, a)]
            cont = (0.0, 0.0) if term else value[s2]
            qs.append((float(w @ r) + cont[0], -1.0 + cont[1]))
        top = max(q[0] for q in qs)
        policy[s] = max((a for a in range(n_actions) if qs[a][0] >= top - tol), key=lambda a: qs[a][1])
    return policy


def rollout(model, start, policy: Callable | dict, max_steps: int = 1000) -> np.ndarray:
    """Undiscounted vector return of a deterministic policy from ``start``."""
    s, total = start, None
    for _ in range(max_steps):
        a = policy[s] if isinstance(policy, dict) else policy(s)
        s, r, term = model[(s, a)]
        total = r.copy() if total is None else total + r
        if term:
            break
    return total


# -- TLO's ordering and its tabular learner (the reference the deep TLO's objective follows) --
def tlo_key(q: np.ndarray, thresholds: list[float], order: list[int]) -> tuple[float, ...]:
    """Sort key of a Q-vector under TLO: thresholded values in priority order, the last raw, then raw ties."""
    q = np.asarray(q, dtype=np.float64)
    head = tuple(float(min(q[i], thresholds[k])) for k, i in enumerate(order[:-1]))
    return head + (float(q[order[-1]]),) + tuple(float(q[i]) for i in order)


def tlo_better(qa: np.ndarray, qb: np.ndarray, thresholds: list[float], order: list[int]) -> int:
    """+1 if ``qa`` is preferred to ``qb`` under TLO, -1 if ``qb`` is, 0 on a full tie."""
    ka, kb = tlo_key(qa, thresholds, order), tlo_key(qb, thresholds, order)
    return int(ka > kb) - int(ka < kb)


def tlo_greedy(qs: list[np.ndarray], thresholds: list[float], order: list[int]) -> int:
    """The TLO-best action (the first on a full tie)."""
    best = 0
    for a in range(1, len(qs)):
        if tlo_better(qs[a], qs[best], thresholds, order) > 0:
            best = a
    return best


def tlo_value_iteration(model, states, n_actions: int, thresholds, order, iterations: int = 400) -> dict:
    """Tabular TLO Q-learning to convergence on a deterministic model (synchronous sweeps, gamma = 1)."""
    n = len(order)
    q = {(s, a): np.zeros(n) for s in states for a in range(n_actions)}
    for _ in range(iterations):
        new = {}
        for (s, a), _v in q.items():
            s2, r, term = model[(s, a)]
            if term:
                new[(s, a)] = r.copy()
            else:
                nxt = [q[(s2, b)] for b in range(n_actions)]
                new[(s, a)] = r + nxt[tlo_greedy(nxt, thresholds, order)]
        done = all(np.allclose(new[k], q[k]) for k in q)
        q = new
        if done:
            break
    return {s: tlo_greedy([q[(s, a)] for a in range(n_actions)], thresholds, order) for s in states}
