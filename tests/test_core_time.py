"""docs/data/core_time.py, the one-commit run's price: each run charged its share of the cores, hand-computed."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "docs" / "data"))

from core_time import log_intervals, share_in_testing, shared_core_seconds  # noqa: E402


def test_each_run_is_charged_its_share_of_the_cores_and_nothing_while_stopped():
    runs = [(0.0, 10.0), (0.0, 10.0), (5.0, 15.0)]
    # 0-5: two runs on two cores, 5 s each; 5-10: three runs, 2/3 of 5 s each; 10-15: the third alone
    assert shared_core_seconds(runs, [], 2) == pytest.approx([5 + 10 / 3, 5 + 10 / 3, 10 / 3 + 5])
    # a test suite beside them from 0 to 5: three busy, 2/3 of 5 s each for the first two
    assert shared_core_seconds(runs, [(0.0, 5.0)], 2)[:2] == pytest.approx([10 / 3 + 10 / 3] * 2)
    # the third stopped from 5 to 10 (a resumed run keeps its first start): neither charged nor busy then
    assert shared_core_seconds(runs, [], 2, [({2}, 5.0, 10.0)]) == pytest.approx([10.0, 10.0, 5.0])


def test_a_runs_test_share_is_its_share_of_the_control_steps():
    assert share_in_testing(13_200, 15_000) == pytest.approx(15_000 / 28_200)
    assert share_in_testing(0, 15_000) == 1.0 and share_in_testing(0, 0) == 1.0  # a floor or the ceiling: all test


def test_the_logs_beside_and_paused_lines_become_intervals():
    log = "\n".join(
        [
            "start 2026-12-20T17:00:00Z commit abc",
            "beside 2026-12-20T17:00:00Z/2026-12-20T17:00:10Z short pytest runs in one process",
            "beside-start 2026-12-20T17:01:00Z make test (two pytest workers)",
            "seed 0 libraries-first exit 0 2026-12-20T17:01:30Z",
            "beside-start 2026-12-20T17:01:40Z pack",
            "beside-end 2026-12-20T17:01:50Z pack",
            "beside-end 2026-12-20T17:02:00Z make test",
            "paused-start 2026-12-20T17:03:00Z all: stopped for make test",
            "paused-end 2026-12-20T17:03:30Z all: continued",
            "paused 2026-12-20T17:04:00Z/2026-12-20T17:04:05Z capql: the machine's stop",
        ]
    )
    t0 = 1_797_786_000.0  # 2026-12-20T17:00:00Z
    beside, paused = log_intervals(log)
    # the one-line form once; make test twice (its two workers); an end closes the open start of its label
    assert [(a - t0, b - t0) for a, b in beside] == [(0, 10), (100, 110), (60, 120), (60, 120)]
    assert [(w, a - t0, b - t0) for w, a, b in paused] == [("all", 180, 210), ("capql", 240, 245)]
