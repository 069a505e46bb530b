"""A pytest plugin: each test's CPU seconds (this process and the subprocesses it waited for) and wall seconds,
written as JSON at the end.  CPU time moves less than wall time when other work shares the cores.

    CPU_DURATIONS=/tmp/durations.json PYTHONPATH=docs/data .venv/bin/python -m pytest -p cpu_durations -n 0 -q

Under pytest-xdist (``-n 2``) each worker writes its own rows, to ``/tmp/durations.json.gw0`` and so on.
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
    path = os.environ.get("CPU_DURATIONS", "cpu_durations.json")
    worker = os.environ.get("PYTEST_XDIST_WORKER")  # set in each pytest-xdist worker
    if worker is None and getattr(session.config.option, "numprocesses", None):
        return  # the xdist controller, which runs no test: its workers write the rows
    with open(f"{path}.{worker}" if worker else path, "w") as f:
        json.dump(_rows, f)
