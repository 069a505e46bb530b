"""A run's front metrics against hand-computed cases."""

import numpy as np
import pytest


def test_a_runs_front_metrics_follow_morl_baselines_definitions_on_a_hand_computed_front():
    from gim.metrics import expected_utility, front_metrics, front_of, sparsity

    points = np.array([[1.0, 5.0], [3.0, 3.0], [3.0, 3.0], [5.0, 1.0], [2.0, 2.0]])  # a duplicate, a dominated point
    front = front_of(points)
    assert sorted(map(tuple, front)) == [(1.0, 5.0), (3.0, 3.0), (5.0, 1.0)]
    # per objective the sorted gaps are 2 and 2: (4 + 4) + (4 + 4) = 16, over 3 - 1 points
    assert sparsity(front) == pytest.approx(8.0)
    assert sparsity(front[:1]) == 0.0
    # w = (1, 0): best 5; w = (0.5, 0.5): best 3; mean 4
    assert expected_utility(front, [[1.0, 0.0], [0.5, 0.5]]) == pytest.approx(4.0)
    m = front_metrics(points, [[1.0, 0.0], [0.5, 0.5]], np.array([0.0, 0.0]))
    # the staircase over (0, 0): 1 x 5 + (3 - 1) x 3 + (5 - 3) x 1 = 13
    assert m == {"hypervolume": pytest.approx(13.0), "expected_utility": 4.0, "sparsity": 8.0, "cardinality": 3.0}


def test_a_reference_point_of_the_wrong_length_gives_no_hypervolume_and_no_crash():
    from gim.metrics import front_metrics

    m = front_metrics(np.array([[1.0, 2.0]]), [[0.5, 0.5]], np.array([0.0, 0.0, 0.0]))
    assert np.isnan(m["hypervolume"]) and m["cardinality"] == 1.0 and m["expected_utility"] == 1.5


def test_a_full_disk_is_recognised_through_the_chain_sqlite_included():
    import errno
    import sqlite3

    from gim.errors import disk_full

    assert disk_full(OSError(errno.ENOSPC, "No space left on device", "/x/y")) == "no space left on device writing /x/y"
    wrapped = RuntimeError("logging failed")
    wrapped.__cause__ = sqlite3.OperationalError("database or disk is full")
    assert disk_full(wrapped) == "no space left on device writing the MLflow store"
    assert disk_full(ValueError("something else")) is None
