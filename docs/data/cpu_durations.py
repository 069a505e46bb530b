"""A pytest plugin: each test's CPU seconds (this process and the subprocesses it waited for) and wall seconds,
written as JSON at the end.  CPU time moves less than wall time when other work shares the cores.

    CPU_DURATIONS=/tmp/durations.json PYTHONPATH=docs/data .venv/bin/python -m pytest -p cpu_durations -n 0 -q
"""

import json
import os
import resource
import time

import pytest

_rows: list[tuple[str, float, float]] = []


def _cpu() -> float:
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    cpu, wall = _cpu(), time.perf_counter()
    yield
    _rows.append((item.nodeid, _cpu() - cpu, time.perf_counter() - wall))


def pytest_sessionfinish(session):
    with open(os.environ.get("CPU_DURATIONS", "cpu_durations.json"), "w") as f:
        json.dump(_rows, f)
