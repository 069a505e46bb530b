"""MLflow records: several processes starting at once on a fresh SQLite store."""

import os
import subprocess
import sys

WORKER = """
import sys
import mlflow
from gim.tracking import ensure_experiment
exp_id = ensure_experiment("race", sys.argv[1])
with mlflow.start_run(experiment_id=exp_id):
    mlflow.log_param("worker", sys.argv[2])
"""


def test_processes_starting_together_on_a_fresh_sqlite_store_all_record_their_run(tmp_path):
    """Without the store lock, MLflow's first-use schema migration races and most of the workers die."""
    import mlflow

    env = {k: v for k, v in os.environ.items() if k != "MLFLOW_TRACKING_URI"}
    procs = [
        subprocess.Popen([sys.executable, "-c", WORKER, str(tmp_path), str(i)], env=env, stderr=subprocess.PIPE)
        for i in range(4)
    ]
    errors = [p.communicate(timeout=300)[1].decode()[-300:] for p in procs]
    assert [p.returncode for p in procs] == [0, 0, 0, 0], errors
    mlflow.set_tracking_uri(f"sqlite:///{tmp_path / 'mlflow.db'}")
    runs = mlflow.search_runs(experiment_names=["race"])
    assert sorted(runs["params.worker"]) == ["0", "1", "2", "3"]


def test_the_store_lock_sits_beside_the_sqlite_database_named_by_the_uri(tmp_path, monkeypatch):
    from gim.tracking import ensure_experiment

    db = tmp_path / "elsewhere" / "store.db"
    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{db}")
    first = ensure_experiment("x", tmp_path / "runs")
    assert ensure_experiment("x", tmp_path / "runs") == first
    assert sorted(p.name for p in db.parent.iterdir()) == ["store.db", "store.db.lock"]
