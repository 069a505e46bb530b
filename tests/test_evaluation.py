"""Metrics and statistics against hand-computed cases and brute force."""

import itertools

import numpy as np
import pytest

from gim.metrics import (
    hypervolume,
    nondominated,
    normalised_hypervolumes,
    sum_of_median_rewards,
)
from gim.stats import comparison_table, holm, min_wilcoxon_p, paired_wilcoxon, percentage_improvement


def test_sum_of_median_rewards_on_a_toy_run():
    per_pref = [[1.0, 5.0, 3.0], [-2.0, -4.0], [10.0]]  # medians 3, -3, 10
    medians = [float(np.median(r)) for r in per_pref]
    assert sum_of_median_rewards(medians) == 10.0


def test_hypervolume_by_hand():
    # maximisation, ref (0, 0): points (3, 1), (1, 3) -> 3 + 3 - 1 = 5
    assert hypervolume(np.array([[3.0, 1.0], [1.0, 3.0]]), np.array([0.0, 0.0])) == pytest.approx(5.0)
    assert hypervolume(np.array([[3.0, 1.0], [2.0, 0.5]]), np.array([0.0, 0.0])) == pytest.approx(3.0)
    assert hypervolume(np.array([[-1.0, 5.0]]), np.array([0.0, 0.0])) == 0.0  # does not dominate the reference


def test_normalised_hypervolume_by_hand():
    ref = np.array([0.0, 0.0])
    hv = normalised_hypervolumes({"a": np.array([[3.0, 1.0]]), "b": np.array([[1.0, 3.0]])}, ref)
    assert hv == {"a": pytest.approx(3 / 5), "b": pytest.approx(3 / 5)}
    np.testing.assert_array_equal(nondominated(np.array([[3, 1], [2, 0.5], [1, 3]])), [[3, 1], [1, 3]])


def _brute_hv(points, ref, grid=None):
    """Exact hypervolume by inclusion-exclusion over all subsets (small sets only)."""
    total = 0.0
    n = len(points)
    for k in range(1, n + 1):
        for subset in itertools.combinations(points, k):
            corner = np.min(np.array(subset), axis=0)
            vol = np.prod(np.clip(corner - ref, 0, None))
            total += (-1) ** (k + 1) * vol
    return total


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("seed", range(5))
def test_hypervolume_agrees_with_brute_force(dim, seed):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(0, 10, size=(7, dim))
    ref = np.zeros(dim)
    assert hypervolume(pts, ref) == pytest.approx(_brute_hv(pts, ref), rel=1e-9)


def test_holm_on_a_known_case():
    # sorted p: 0.01 (x3 = 0.03), 0.02 (x2 = 0.04), 0.04 (x1 = 0.04)
    assert holm([0.04, 0.01, 0.02]) == pytest.approx([0.04, 0.03, 0.04])
    assert holm([0.5, 0.9]) == pytest.approx([1.0, 1.0])  # 0.5 x 2 = 1; 0.9 x 1 is lifted to stay monotone


def test_wilcoxon_table_on_a_known_case():
    ours = {s: 10.0 + s for s in range(6)}
    all_better = {s: float(s) for s in range(6)}  # ours is larger on all 6 pairs: exact p = 2 / 2**6
    mixed = {0: 9.0, 1: 12.0, 2: 11.0, 3: 14.0, 4: 13.0, 5: 16.0}  # differences +1, -1, +1, -1, +1, -1
    rows = {r["method"]: r for r in comparison_table(ours, {"tlo": all_better, "ols": mixed})}
    assert rows["tlo"]["p"] == pytest.approx(0.03125)
    # each test alone could reach 2 / 2**6, but Holm over the two doubles the first: 0.0625, never < 0.05
    assert rows["tlo"]["n_pairs"] == 6 and rows["tlo"]["attainable_p"] == pytest.approx(0.0625)
    assert not rows["tlo"]["can_reach_005"]
    assert rows["ols"]["p"] == pytest.approx(1.0)
    assert rows["tlo"]["p_holm"] == pytest.approx(0.0625) and rows["ols"]["p_holm"] == pytest.approx(1.0)
    assert rows["tlo"]["improvement_pct"] == pytest.approx(100 * (12.5 - 2.5) / 2.5)
    assert percentage_improvement(np.array([3.0]), np.array([-2.0])) == pytest.approx(250.0)


def test_five_pairs_can_never_be_significant():
    assert min_wilcoxon_p(5) == 0.0625 and min_wilcoxon_p(6) == 0.03125
    r = paired_wilcoxon({s: 1.0 + s for s in range(5)}, {s: 0.0 for s in range(5)})
    assert r["p"] == pytest.approx(0.0625) and r["min_p"] == pytest.approx(0.0625)
    # six pairs, but one difference is 0: it is dropped, and five non-zero pairs cannot reach 0.05 either
    r = paired_wilcoxon({s: 1.0 + s for s in range(6)}, {0: 1.0, 1: 0.0, 2: 0.0, 3: 0.0, 4: 0.0, 5: 0.0})
    assert r["n_pairs"] == 6 and r["n_nonzero"] == 5 and r["min_p"] == pytest.approx(0.0625)


def test_the_noise_study_resamples_test_episodes_per_preference():
    import pandas as pd

    from gim.evaluation.noise import resampled_sums

    # two preferences: one always -10; in the other 3 of 10 episodes miss the treasure (-150), 7 reach it (-20)
    rows = [{"block": 0, "scalarised": -10.0}] * 4 + [{"block": 1, "scalarised": -150.0}] * 3
    rows += [{"block": 1, "scalarised": -20.0}] * 7
    test = pd.DataFrame(rows)
    one = resampled_sums(test, 1, draws=4000)
    assert set(np.unique(one)) == {-160.0, -30.0}  # k = 1: one episode decides the whole preference
    assert abs(np.mean(one == -160.0) - 0.3) < 0.03
    many = resampled_sums(test, 21, draws=4000)  # an odd k: the median is one of the two values
    assert np.mean(many == -160.0) < 0.05 and many.std() < one.std() / 2
