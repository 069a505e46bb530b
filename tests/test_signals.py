"""Interrupted runs: SIGINT exits 130 and SIGTERM 143 with one line saying where the run resumes, the MLflow run
is KILLED, and the run started again ends exactly as an uninterrupted one."""

import json
import os
import signal
import subprocess
import time

import pytest

from conftest import GIM_CLI


def _smoke_im_morl(tmp_path):
    """A 12-block smoke IM-MORL run's command, environment and checkpoint state file."""
    env = dict(os.environ, MLFLOW_TRACKING_URI=f"sqlite:///{tmp_path}/mlflow.db")
    args = [*GIM_CLI, "morl", "run", "method=im_morl", "protocol.train_episodes=12", f"runs_dir={tmp_path}"]
    return args, env, tmp_path / "morl" / "ts" / "stationary" / "im_morl" / "seed0" / "checkpoint" / "state.json"


def _wait_for(proc, ready, timeout=240):
    """Poll until ``ready()`` while ``proc`` lives (its stderr on an early exit)."""
    deadline = time.time() + timeout
    while not ready():
        assert proc.poll() is None and time.time() < deadline, proc.stderr.read() if proc.poll() else "timeout"
        time.sleep(0.2)


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_kills_the_run_cleanly_and_it_resumes_exactly(tmp_path, sig, code):
    import mlflow

    uri = f"sqlite:///{tmp_path}/mlflow.db"
    args, env, state = _smoke_im_morl(tmp_path)
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    _wait_for(proc, lambda: state.is_file() and json.loads(state.read_text()).get("blocks_done", 0) >= 2)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == code
    last = err.strip().splitlines()[-1]
    assert last.startswith(f"gim: interrupted by {signal.Signals(sig).name}; ")
    assert "resumes after block" in last and "when the same command runs again" in last
    mlflow.set_tracking_uri(uri)
    (run,) = mlflow.search_runs(experiment_names=["gim-morl"], output_format="list")
    assert run.info.status == "KILLED"
    # started again it finishes, under the same MLflow run, with the numbers of an uninterrupted run
    out = subprocess.run(args, capture_output=True, text=True, env=env, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "resuming" in out.stderr
    (run,) = mlflow.search_runs(experiment_names=["gim-morl"], output_format="list")
    assert run.info.status == "FINISHED"
    whole = tmp_path / "whole"
    ref = subprocess.run(
        [*args[:-1], f"runs_dir={whole}"],
        capture_output=True,
        text=True,
        env=dict(env, MLFLOW_TRACKING_URI=f"sqlite:///{whole}.db"),
        timeout=300,
    )
    assert ref.returncode == 0, ref.stderr
    a = json.loads((state.parent.parent / "summary.json").read_text())
    b = json.loads((whole / "morl" / "ts" / "stationary" / "im_morl" / "seed0" / "summary.json").read_text())
    assert a["median_scalarised"] == b["median_scalarised"]


def test_a_second_writer_on_the_same_run_folder_is_refused_with_the_holders_pid(tmp_path):
    args, env, state = _smoke_im_morl(tmp_path)
    first = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    _wait_for(first, state.is_file)
    second = subprocess.run(args, capture_output=True, text=True, env=env, timeout=120)
    assert second.returncode == 2
    assert second.stderr.strip().splitlines() == [
        f"gim: error: {state.parent.parent} is being written by process {first.pid}; wait for it to finish or "
        "stop it first"
    ]
    first.kill()  # SIGKILL: no handler runs, the kernel drops the lock with the process
    first.wait()
    third = subprocess.run(args, capture_output=True, text=True, env=env, timeout=300)
    assert third.returncode == 0, third.stderr  # the stale lock file is taken over, the run resumes
    assert "resuming" in third.stderr


def test_a_kill_at_the_end_of_a_run_leaves_it_resumable_and_the_rerun_completes_it(tmp_path, monkeypatch):
    """The file that marks a run finished (summary.json) is written last: a kill just before it leaves a run that
    the same command completes from its checkpoint, without training again."""
    import mlflow

    from gim import runs
    from gim.config import compose
    from gim.errors import Interrupted
    from gim.morl.protocol import run_protocol

    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path}/mlflow.db")
    cfg = compose(["method=random_actions", f"runs_dir={tmp_path}"])
    real = runs.write_json_atomic

    def killed(path, data):
        if path.name == "summary.json":
            raise Interrupted(signal.SIGTERM)
        real(path, data)

    monkeypatch.setattr(runs, "write_json_atomic", killed)
    with pytest.raises(Interrupted):
        run_protocol(cfg, progress=False)
    folder = tmp_path / "morl" / "ts" / "stationary" / "random_actions" / "seed0"
    assert not (folder / "summary.json").exists() and (folder / "config.yaml").is_file()
    monkeypatch.setattr(runs, "write_json_atomic", real)
    summary = run_protocol(cfg, progress=False)
    assert json.loads((folder / "summary.json").read_text()) == summary
    mlflow.set_tracking_uri(f"sqlite:///{tmp_path}/mlflow.db")
    (run,) = mlflow.search_runs(experiment_names=["gim-morl"], output_format="list")
    assert run.info.status == "FINISHED" and run.data.metrics["sum_of_median_rewards"] == pytest.approx(
        summary["sum_of_median_rewards"]
    )


def test_a_full_disk_is_one_line_and_the_last_checkpoint_resumes_exactly(tmp_path, monkeypatch, capsys):
    """ENOSPC injected into the third checkpoint's replay buffer (a real OSError, as a full disk raises it): one
    line, exit 2, the checkpoint before it intact; the same command afterwards resumes and gives a clean run's
    numbers."""
    import errno
    import json

    import numpy as np

    from conftest import run_cli

    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path}/mlflow.db")
    args = ["morl", "run", "method=im_morl", "protocol.train_episodes=6"]
    code, _, _ = run_cli(monkeypatch, capsys, *args, f"runs_dir={tmp_path}/clean")
    assert code == 0
    clean = json.loads((tmp_path / "clean/morl/ts/stationary/im_morl/seed0/summary.json").read_text())

    real, calls = np.savez, []

    def savez(path, *a, **k):
        calls.append(path)
        if len(calls) == 3:
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        return real(path, *a, **k)

    monkeypatch.setattr(np, "savez", savez)
    code, _, err = run_cli(monkeypatch, capsys, *args, f"runs_dir={tmp_path}/full")
    lines = err.strip().splitlines()
    assert code == 2 and lines[-1].startswith(f"gim: error: no space left on device writing {calls[2]}")
    assert "Traceback" not in err
    out = tmp_path / "full/morl/ts/stationary/im_morl/seed0"
    state = json.loads((out / "checkpoint/state.json").read_text())
    assert state["blocks_done"] == 2 and (out / "checkpoint" / state["method_dir"]).is_dir()
    assert not (out / "summary.json").exists()
    monkeypatch.setattr(np, "savez", real)
    code, _, err = run_cli(monkeypatch, capsys, *args, f"runs_dir={tmp_path}/full")
    assert code == 0 and "resuming" in err
    resumed = json.loads((out / "summary.json").read_text())
    assert resumed["median_scalarised"] == clean["median_scalarised"]
    assert resumed["mean_vector_returns"] == clean["mean_vector_returns"]


def test_ctrl_c_in_a_sweep_stops_it_at_the_interrupted_job(tmp_path):
    """Ctrl-C (SIGINT to the terminal's process group) while a joblib sweep's first job runs: exit 130, and no
    later job starts."""
    env = dict(os.environ, MLFLOW_TRACKING_URI=f"sqlite:///{tmp_path}/mlflow.db")
    args = [
        *GIM_CLI,
        *("morl", "run", "-m", "method=im_morl", "protocol.train_episodes=12", "seed=0,1,2"),
        *("hydra/launcher=joblib", "hydra.launcher.n_jobs=1", f"runs_dir={tmp_path}"),
    ]
    proc = subprocess.Popen(
        args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, start_new_session=True
    )
    state = tmp_path / "morl" / "ts" / "stationary" / "im_morl" / "seed0" / "checkpoint" / "state.json"
    _wait_for(proc, lambda: state.is_file() and json.loads(state.read_text()).get("blocks_done", 0) >= 2)
    os.killpg(proc.pid, signal.SIGINT)  # what a terminal's Ctrl-C sends: the whole group, workers included
    _, err = proc.communicate(timeout=180)
    assert proc.returncode == 130, err[-2000:]
    assert "gim: interrupted by SIGINT" in err
    for seed in (1, 2):
        assert not (tmp_path / "morl" / "ts" / "stationary" / "im_morl" / f"seed{seed}").exists()
    assert not (state.parent.parent / "summary.json").exists()


def test_a_bullet_client_stopped_inside_its_constructor_is_deleted_without_an_error():
    """A signal can stop ``BulletClient.__init__`` before ``pybullet.connect`` returns; the half-made client's
    ``__del__`` then ran at exit and printed "AttributeError: module 'pybullet' has no attribute '_client'" after
    the run's own interruption line (the SIGTERM test saw it once in CI)."""
    from pybullet_utils.bullet_client import BulletClient as Upstream

    from gim.envs.sim import BulletClient

    half = BulletClient.__new__(BulletClient)  # what __init__ leaves when stopped before the connection
    half.__del__()  # nothing to disconnect, no error
    assert half._client == -1
    with pytest.raises(AttributeError, match="_client"):
        Upstream.__new__(Upstream).__del__()


class _SignalInAFinaliser:
    """An object whose ``__del__`` takes the signal, as a PyBullet client's disconnect at an env reset can: Python
    swallows what a finaliser raises (it only prints it)."""

    def __del__(self):
        from gim.errors import raise_interrupted

        raise_interrupted(signal.SIGTERM, None)


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
def test_a_signal_swallowed_by_a_finaliser_stops_the_run_at_the_next_block(tmp_path, monkeypatch):
    from gim import errors, runs
    from gim.config import compose
    from gim.morl.protocol import run_protocol

    errors.clear_interrupted()
    _SignalInAFinaliser()  # collected at once: the raise inside it is swallowed, the signal stays pending
    with pytest.raises(errors.Interrupted) as raised:
        errors.check_interrupted()
    assert raised.value.exit_code == 143
    errors.clear_interrupted()
    errors.check_interrupted()  # nothing pending: no-op

    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path}/mlflow.db")
    real = runs.write_state

    def write_state(ckpt, state):
        real(ckpt, state)
        if state.get("blocks_done") == 3:  # the signal arrives in a finaliser during block 4
            _SignalInAFinaliser()

    monkeypatch.setattr(runs, "write_state", write_state)
    cfg = compose(["method=random_actions", f"runs_dir={tmp_path}"])
    with pytest.raises(errors.Interrupted) as raised:
        run_protocol(cfg, progress=False)
    out = tmp_path / "morl" / "ts" / "stationary" / "random_actions" / "seed0"
    assert "resumes after block 3 when the same command runs again" in raised.value.where
    assert json.loads((out / "checkpoint" / "state.json").read_text())["blocks_done"] == 3
    assert not (out / "summary.json").exists()
    assert errors._pending == []  # reported once, on its way out

    # in the last block: the run stops before its summary, and the same command only writes it
    total = 16  # smoke: 6 training blocks and 10 test blocks

    def last(ckpt, state):
        real(ckpt, state)
        if state.get("blocks_done") == total:
            _SignalInAFinaliser()

    monkeypatch.setattr(runs, "write_state", last)
    with pytest.raises(errors.Interrupted) as raised:
        run_protocol(cfg, progress=False)
    assert f"resumes after block {total} when" in raised.value.where and not (out / "summary.json").exists()
    monkeypatch.setattr(runs, "write_state", real)
    summary = run_protocol(cfg, progress=False)
    assert (out / "summary.json").is_file() and len(summary["median_scalarised"]) == 10
