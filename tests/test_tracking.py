"""MLflow records: several processes starting at once on a fresh SQLite store; a new store seeded from a template."""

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


def test_a_new_store_seeded_from_the_template_is_the_store_mlflow_migrates_itself(tmp_path, monkeypatch):
    """A new SQLite store starts as a copy of an empty migrated one: the same tables, indexes and schema revision
    as a store MLflow builds itself, the same Default experiment, and an existing store is never replaced."""
    import sqlite3

    import mlflow

    from gim.tracking import seed_new_store

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.chdir(tmp_path)
    own, seeded = tmp_path / "own.db", tmp_path / "seeded.db"
    mlflow.MlflowClient(f"sqlite:///{own}").search_experiments()  # MLflow creates and migrates it
    assert seed_new_store(f"sqlite:///{seeded}")
    assert (tmp_path / "cache" / "gim-morl" / f"mlflow-{mlflow.__version__}-empty.db").is_file()
    client = mlflow.MlflowClient(f"sqlite:///{seeded}")
    exp = client.create_experiment("kept")
    assert not seed_new_store(f"sqlite:///{seeded}")
    assert client.get_experiment(exp).name == "kept"

    def schema(path):
        """Every table's and index's definition, its clauses as a sorted list: alembic's table rebuilds write a
        table's constraints in an order that changes from one process to the next."""
        con = sqlite3.connect(path)
        rows = con.execute("SELECT type, name, sql FROM sqlite_master ORDER BY type, name").fetchall()
        revision = con.execute("SELECT version_num FROM alembic_version").fetchall()
        con.close()
        return [
            (kind, name, sorted(line.strip().rstrip(",") for line in (sql or "").splitlines()))
            for kind, name, sql in rows
        ], revision

    assert schema(seeded) == schema(own)
    defaults = [mlflow.MlflowClient(f"sqlite:///{p}").get_experiment("0") for p in (own, seeded)]
    assert [(e.name, e.artifact_location) for e in defaults] == [("Default", defaults[0].artifact_location)] * 2
    assert not list(tmp_path.glob("*.part"))
    # a damaged template is made again; a URI's query string is not part of the file's name
    template = tmp_path / "cache" / "gim-morl" / f"mlflow-{mlflow.__version__}-empty.db"
    template.write_bytes(b"not a database")
    assert seed_new_store(f"sqlite:///{tmp_path / 'third.db'}?timeout=30")
    assert schema(tmp_path / "third.db") == schema(own)
    assert not list((tmp_path / "cache" / "gim-morl").glob("*.part")) and not list(tmp_path.glob("*timeout*"))
