"""OLS and TLO: unit tests on hand-computed cases and validation on MO-Gymnasium's deep-sea-treasure."""

import mo_gymnasium as mo_gym
import numpy as np
import pytest
from tabular import (
    lexicographic_value_iteration,
    rollout,
    tabular_model,
    tlo_better,
    tlo_greedy,
    tlo_key,
    tlo_value_iteration,
)

from gim.config import compose
from gim.morl.methods.ols import corner_weights, max_possible_improvement, optimistic_linear_support
from gim.morl.protocol import run_protocol

# -- OLS on a hand-computed two-objective partial CCS -----------------------


def test_ols_corner_weights_and_priorities_by_hand():
    S = [np.array([10.0, 0.0]), np.array([0.0, 10.0])]
    searched = [(np.array([1.0, 0.0]), 10.0), (np.array([0.0, 1.0]), 10.0)]
    cws = corner_weights(S)
    np.testing.assert_allclose(cws, [[0.0, 1.0], [0.5, 0.5], [1.0, 0.0]])
    # optimistic LP at (0.5, 0.5): max 0.5 v1 + 0.5 v2 st v1 <= 10, v2 <= 10 -> 10; S gives 5
    assert max_possible_improvement(np.array([0.5, 0.5]), S, searched) == pytest.approx(5.0)
    S.append(np.array([6.0, 6.0]))
    searched.append((np.array([0.5, 0.5]), 6.0))
    cws = corner_weights(S)
    np.testing.assert_allclose(cws, [[0.0, 1.0], [0.4, 0.6], [0.6, 0.4], [1.0, 0.0]])
    # at (0.6, 0.4): LP vertices (10, 2) -> 6.8 and (2, 10) -> 5.2; S gives 6 -> 0.8
    assert max_possible_improvement(np.array([0.6, 0.4]), S, searched) == pytest.approx(0.8)
    assert max_possible_improvement(np.array([0.4, 0.6]), S, searched) == pytest.approx(0.8)


def test_ols_stops_once_no_corner_can_improve():
    points = [np.array([10.0, 0.0]), np.array([6.0, 6.0]), np.array([0.0, 10.0])]
    S, history = optimistic_linear_support(lambda w: max(points, key=lambda p: w @ p), epsilon=1e-6)
    assert sorted(map(tuple, S)) == [(0.0, 10.0), (6.0, 6.0), (10.0, 0.0)]
    assert len(history) == 5  # two ends, the middle, then the two new corners improve nothing


# -- OLS and TLO against deep-sea-treasure's known fronts ---------------------


def _dst(name):
    env = mo_gym.make(name)
    env.reset(seed=0)
    u = env.unwrapped
    states = [(r, c) for r in range(11) for c in range(11) if u.sea_map[r][c] != -10]
    return env, states, tabular_model(env, states, 4)


def _hull_vertices(front):
    """Points of the convex coverage set that are vertices (not on an edge between two others)."""
    pts = sorted(front, key=lambda p: p[0])
    out = []
    for p in pts:
        inner = any((a[0] < p[0] < b[0]) and np.isclose(np.cross(b - a, p - a), 0.0) for a in pts for b in pts)
        if not inner and any(
            all(np.dot(w, p) >= np.dot(w, q) - 1e-9 for q in pts)
            for w in [np.array([x, 1 - x]) for x in np.linspace(0, 1, 2001)]
        ):
            out.append(tuple(p))
    return out


def test_ols_returns_the_convex_hull_of_deep_sea_treasure():
    env, states, model = _dst("deep-sea-treasure-v0")
    front = [np.asarray(p, dtype=float) for p in env.unwrapped.pareto_front(gamma=1.0)]
    S, _ = optimistic_linear_support(
        lambda w: rollout(model, (0, 0), lexicographic_value_iteration(model, states, 4, w)), epsilon=1e-6
    )
    got = {tuple(np.round(v, 3)) for v in S}
    vertices = set(_hull_vertices(front))
    assert len(vertices) == 9 and (20.3, -14.0) not in vertices
    assert vertices <= got <= vertices | {(20.3, -14.0)}
    for v in got:  # nothing dominated
        assert not any(np.all(np.array(q) >= v) and np.any(np.array(q) > v) for q in got)


def test_ols_on_the_concave_front_finds_only_the_supported_two():
    env, states, model = _dst("deep-sea-treasure-concave-v0")
    S, _ = optimistic_linear_support(
        lambda w: rollout(model, (0, 0), lexicographic_value_iteration(model, states, 4, w)), epsilon=1e-6
    )
    assert sorted(tuple(np.round(v, 3)) for v in S) == [(1.0, -1.0), (124.0, -19.0)]


def test_tlo_reaches_every_treasure_of_the_concave_front():
    env, states, model = _dst("deep-sea-treasure-concave-v0")
    front = sorted(tuple(map(float, p)) for p in env.unwrapped.pareto_front(gamma=1.0))
    reached = []
    for value, _ in front:
        policy = tlo_value_iteration(model, states, 4, thresholds=[value], order=[0, 1])
        reached.append(tuple(rollout(model, (0, 0), policy)))
    assert sorted(reached) == front
    assert len(front) == 10


# -- the TLO ordering, rule by rule -----------------------------------------


def test_tlo_threshold_hit_beats_a_miss():
    # primary objective 0 thresholded at 5: 6 reaches it, 4 does not
    assert tlo_better(np.array([6.0, -10.0]), np.array([4.0, 0.0]), [5.0], [0, 1]) == 1


def test_tlo_threshold_tie_is_decided_by_the_next_objective():
    # both exceed the threshold: min(., 5) ties at 5, the secondary decides (-2 beats -3)
    assert tlo_better(np.array([9.0, -3.0]), np.array([6.0, -2.0]), [5.0], [0, 1]) == -1


def test_tlo_last_objective_is_unthresholded():
    assert tlo_key(np.array([3.0, 100.0]), [1.0], [0, 1]) == (1.0, 100.0, 3.0, 100.0)
    assert tlo_better(np.array([1.0, 50.0]), np.array([1.0, 40.0]), [1.0], [0, 1]) == 1


def test_tlo_raw_values_break_remaining_ties():
    # thresholded primary ties (both >= 2), secondary ties: the raw primary decides
    assert tlo_better(np.array([7.0, -1.0]), np.array([3.0, -1.0]), [2.0], [0, 1]) == 1
    assert tlo_better(np.array([3.0, -1.0]), np.array([3.0, -1.0]), [2.0], [0, 1]) == 0
    assert tlo_greedy([np.array([3.0, -1.0]), np.array([7.0, -1.0])], [2.0], [0, 1]) == 1


def test_tlo_priority_order_can_put_the_second_objective_first():
    # order [1, 0]: objective 1 thresholded at -5 first
    assert tlo_better(np.array([0.0, -4.0]), np.array([100.0, -6.0]), [-5.0], [1, 0]) == 1


# TS is run for both by test_fair_comparison (non-stationary) and tests/test_comparison_rules.py
@pytest.mark.parametrize("scenario", ["sar", "rg"])
@pytest.mark.parametrize("method", ["ols", "tlo"])
def test_smoke_baselines_finish_on_every_scenario(tmp_path, monkeypatch, scenario, method):
    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path}/mlflow.db")
    s = run_protocol(compose([f"scenario={scenario}", f"method={method}", f"runs_dir={tmp_path}"]), progress=False)
    assert len(s["median_scalarised"]) == 10 and s["method"] == method
    import json

    manifest = json.loads(
        (tmp_path / "morl" / scenario / "stationary" / method / "seed0" / "coverage_set" / "manifest.json").read_text()
    )
    assert manifest["members"] and all("value" in m for m in manifest["members"])
