import contextlib
import os
import signal
import subprocess
import sys
from functools import partial

import numpy as np
import pytest

from gim.envs.robot_env import RobotEnv

#: the env of each scenario (one RobotEnv class composed with a registered scenario)
ArenaEnv = partial(RobotEnv, "arena")
SearchRescueEnv = partial(RobotEnv, "sar")
TreasureSearchEnv = partial(RobotEnv, "ts")
ResourceGatheringEnv = partial(RobotEnv, "rg")

FAR_CORNERS = [
    (2.6, 2.6),
    (2.6, 2.0),
    (2.0, 2.6),
    (2.6, 1.4),
    (1.4, 2.6),
    (2.0, 2.0),
    (2.6, 0.2),
    (0.0, 2.6),
    (-2.6, 2.6),
]


#: the slowest tests, slowest first (20-65 s each on two idle cores, `make test`'s --durations): they start first,
#: dealt in turn to the front of each pytest-xdist worker's share, so that the suite does not end on one of them
#: while the other worker idles
SLOW_FIRST = (
    "test_signals.py::test_a_signal_kills_the_run_cleanly_and_it_resumes_exactly",
    "test_skills.py::test_a_killed_run_resumes_to_the_same_library_and_metrics",
    "test_fair_comparison.py::test_every_method_meets_the_same_layouts_and_spends_the_whole_training_budget",
    "test_morl.py::test_a_killed_morl_run_resumes_to_the_same_results",
    "test_skills.py::test_a_joblib_sweep_records_two_child_runs_under_one_parent",
    "test_signals.py::test_a_second_writer_on_the_same_run_folder_is_refused_with_the_holders_pid",
    "test_morl.py::test_a_submitit_local_sweep_records_both_runs",
    "test_signals.py::test_a_full_disk_is_one_line_and_the_last_checkpoint_resumes_exactly",
    "test_morl.py::test_a_morl_sweep_of_two_seeds_records_two_children_under_one_parent",
    "test_slurm.py::test_a_smoke_sweep_runs_as_a_slurm_job_array_and_records_both_seeds",
    "test_scenario_registry.py::test_a_new_scenario_runs_a_smoke_gim_morl_run_and_draws_its_zone",
    "test_lifelong.py::test_a_smoke_lifelong_run_starts_phase_2_after_the_objects_appear_and_never_before",
)


def deal_slow_first(names: list[str], slow: tuple[str, ...], workers: int) -> list[int]:
    """The order (indices into ``names``) that puts the tests named in ``slow`` (by substring, slowest first) at
    the front of each worker's share, dealt in turn; the rest keep their order.

    pytest-xdist's worksteal scheduler gives worker ``j`` of ``n`` the next ``remaining // (n - j)`` tests of the
    collection, and an idle worker takes half of a busy one's queue from its end."""
    rank = {i: next((r for r, s in enumerate(slow) if s in name), None) for i, name in enumerate(names)}
    first = sorted((i for i in rank if rank[i] is not None), key=lambda i: (rank[i], i))
    rest = [i for i in rank if rank[i] is None]
    order, remaining = [], len(names)
    for j in range(workers):
        size = remaining // (workers - j)
        share = first[j::workers]
        take = max(0, size - len(share))
        order += share + rest[:take]
        rest = rest[take:]
        remaining -= len(share) + take
    return order + rest


def pytest_collection_modifyitems(config, items):
    # each xdist worker collects, and all must hold one order: a function of the node ids and the worker count
    workers = int(getattr(config, "workerinput", {}).get("workercount", 1))
    items[:] = [items[i] for i in deal_slow_first([it.nodeid for it in items], SLOW_FIRST, workers)]


@pytest.fixture(autouse=True)
def _no_pending_signal(monkeypatch):
    """Each test starts with no signal pending (``gim.errors._pending``: the in-process CLI calls install its
    handler in this process)."""
    from gim import errors

    monkeypatch.setattr(errors, "_pending", [])


@pytest.fixture(autouse=True, scope="session")
def _sb3_logs_in_a_temporary_folder(tmp_path_factory):
    """Tests that build SB3 models directly get SB3's default logger; keep its folders out of /tmp."""
    os.environ["SB3_LOGDIR"] = str(tmp_path_factory.mktemp("sb3"))


@pytest.fixture
def make():
    """Build envs and close them after the test."""
    made = []

    def _make(cls, **kw):
        env = cls(**kw)
        made.append(env)
        return env

    yield _make
    for env in made:
        env.close()


def clear_objects(env, keep=()):
    """Move every object but ``keep`` (indices) out of the test's way (top-right area)."""
    k = 0
    for i, o in enumerate(env.objects):
        if i in keep:
            continue
        o.xy = np.array(FAR_CORNERS[k % len(FAR_CORNERS)], dtype=float)
        k += 1


def drive(env, action, steps):
    """Apply one action for ``steps`` steps; return the list of step results."""
    return [env.step(np.asarray(action, dtype=np.float32)) for _ in range(steps)]


FORWARD = [1.0, 1.0, 1.0, 1.0]


__all__ = ["ArenaEnv", "ResourceGatheringEnv", "SearchRescueEnv", "TreasureSearchEnv"]


def constant_library(tmp_path):
    """A library whose skill j always outputs the action [a_j, a_j, 1, 1] with distinct a_j (in tmp_path/lib)."""
    import gymnasium as gym
    import torch

    from gim.skills.library import SkillLibrary, actor_network
    from gim.skills.rewards import SKILL_NAMES

    actors = {}
    for j, name in enumerate(SKILL_NAMES):
        net = actor_network(144, 4, [8])
        with torch.no_grad():
            for p in net.parameters():
                p.zero_()
            net[-2].bias.copy_(torch.atanh(torch.tensor([-0.9 + 0.2 * j, -0.9 + 0.2 * j, 0.5, 0.5])))
        actors[name] = net
    SkillLibrary.save(tmp_path / "lib", actors, gym.spaces.Box(0, 1, (144,)), gym.spaces.Box(-1, 1, (4,)), [8], {}, {})
    return SkillLibrary.load(tmp_path / "lib")


@contextlib.contextmanager
def _signal_handlers_kept():
    """Put back the SIGINT and SIGTERM handlers that ``gim.cli.main`` installs in this process."""
    handlers = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in handlers.items():
            if h is not None:  # (None: a handler set from C, which cannot be put back)
                signal.signal(s, h)


def run_cli(monkeypatch, capsys, *args):
    """``gim ARGS`` in this process: (exit code, stdout, stderr); the SIGINT and SIGTERM handlers it installs are
    put back after."""
    from gim import cli

    monkeypatch.setattr(sys, "argv", ["gim", *args])
    code = 0
    with _signal_handlers_kept():
        try:
            cli.main()
        except SystemExit as exc:
            code = exc.code or 0
    out = capsys.readouterr()
    return code, out.out, out.err


GIM_CLI = (sys.executable, "-m", "gim.cli")  # the CLI as a subprocess, with this interpreter


def gim_in_process(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    """``gim ARGS`` in this process, answered as ``subprocess.run(GIM_CLI + ARGS, capture_output=True)`` would be
    (exit code, stdout, stderr), with ``env``'s variables set for the call.  For the tests whose subject is what
    a command writes, not its process: a fresh interpreter's imports (torch, SB3, MLflow: seconds of CPU) are
    skipped.  Python warnings go into stderr where they happen, under a fresh interpreter's filters (each shown
    once per place; deprecation, import and resource warnings not at all), and so do log records of level
    WARNING and up that reach the root logger; what a C library writes to file descriptor 2 does not, so each
    kind of refusal keeps one test on a real subprocess (an early one, and a late one after the method's
    imports).  An uncaught exception is raised, not turned into exit code 1.  The environment variables, argv
    and the SIGINT and SIGTERM handlers are restored after; other process state (MLflow's tracking URI, torch's
    threads) stays as the command left it, as after ``run_cli``."""
    import io
    import logging
    import warnings

    from gim import cli

    saved_env, saved_argv = dict(os.environ), sys.argv
    out, err, code = io.StringIO(), io.StringIO(), 0
    log = logging.StreamHandler(err)
    log.setLevel(logging.WARNING)

    def show(message, category, filename, lineno, file=None, line=None):
        err.write(warnings.formatwarning(message, category, filename, lineno, line))

    os.environ.update(env or {})
    sys.argv = ["gim", *args]
    logging.getLogger().addHandler(log)
    try:
        with (
            _signal_handlers_kept(),
            warnings.catch_warnings(),
            contextlib.redirect_stdout(out),
            contextlib.redirect_stderr(err),
        ):
            warnings.resetwarnings()  # a fresh interpreter's filters, not pytest's
            warnings.simplefilter("default")
            for quiet in (DeprecationWarning, PendingDeprecationWarning, ImportWarning, ResourceWarning):
                warnings.simplefilter("ignore", quiet)
            warnings.showwarning = show
            try:
                cli.main()
            except SystemExit as exc:
                if isinstance(exc.code, int) or exc.code is None:
                    code = exc.code or 0
                else:  # sys.exit("message"): the interpreter prints it and exits 1
                    err.write(f"{exc.code}\n")
                    code = 1
    finally:
        for k in set(os.environ) - set(saved_env):
            del os.environ[k]
        for k, v in saved_env.items():
            if os.environ.get(k) != v:
                os.environ[k] = v
        logging.getLogger().removeHandler(log)
        sys.argv = saved_argv
    return subprocess.CompletedProcess(["gim", *args], code, out.getvalue(), err.getvalue())


def run_sweep(tmp_path, *args, timeout=300):
    """``python -m gim.cli ARGS runs_dir=tmp_path`` against a fresh SQLite store; returns (parents, children)."""
    import mlflow

    uri = f"sqlite:///{tmp_path}/mlflow.db"
    out = subprocess.run(
        [*GIM_CLI, *args, f"runs_dir={tmp_path}"],
        capture_output=True,
        text=True,
        env=dict(os.environ, MLFLOW_TRACKING_URI=uri),
        timeout=timeout,
    )
    assert out.returncode == 0, out.stderr
    mlflow.set_tracking_uri(uri)
    runs = mlflow.search_runs(experiment_names=["gim-morl"], output_format="list")
    parents = [r for r in runs if "mlflow.parentRunId" not in r.data.tags]
    children = [r for r in runs if "mlflow.parentRunId" in r.data.tags]
    return parents, children


def installed_methods() -> tuple[str, ...]:
    """Every registered method whose optional packages are installed (CAPQL needs the peers extra)."""
    from importlib.util import find_spec

    from gim.morl.methods import method_class, methods

    return tuple(m for m in methods() if all(find_spec(p) for p in method_class(m).requires))
