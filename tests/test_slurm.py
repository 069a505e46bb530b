"""The cluster launcher (``hydra/launcher=cluster``: Hydra's submitit SLURM launcher) against a real one-node
SLURM: a smoke sweep of two seeds goes through ``sbatch`` as a job array, both runs write their records and their
MLflow runs, and the daemons the test started shut down cleanly.  It skips, with the reason, where SLURM cannot
start (not root, the packages absent: ``tests/slurm_cluster.py``)."""

import json
import os
import subprocess
import sys

import pytest
from slurm_cluster import start


@pytest.fixture
def cluster(tmp_path_factory):
    found = start(tmp_path_factory.mktemp("slurm"))
    if isinstance(found, str):
        pytest.skip(found)
    yield found
    assert found.stop() == [], f"daemons still running after shutdown: {found.log()}"


def test_a_smoke_sweep_runs_as_a_slurm_job_array_and_records_both_seeds(cluster, tmp_path):
    import mlflow

    store = f"sqlite:///{tmp_path}/mlflow.db"
    env = {**cluster.env, "MLFLOW_TRACKING_URI": store, "SUBMITIT_LOG_LEVEL": "ERROR"}
    env["PYTHONPATH"] = os.pathsep.join(sys.path)
    command = [
        *("morl", "run", "-m", "scenario=ts", "method=random_actions", "seed=0,1", "budget=smoke"),
        *("hydra/launcher=cluster", "hydra.launcher.partition=debug", "hydra.launcher.mem_gb=1"),
        f"runs_dir={tmp_path}/runs",
    ]
    out = subprocess.run(
        [sys.executable, "-m", "gim.cli", *command], capture_output=True, text=True, env=env, timeout=600
    )
    assert out.returncode == 0, out.stderr[-3000:] + cluster.log()
    assert "Bypassing sacct" not in out.stdout + out.stderr  # SUBMITIT_LOG_LEVEL=ERROR: no accounting, no noise
    for seed in (0, 1):
        summary = json.loads(
            (tmp_path / "runs/morl/ts/stationary/random_actions" / f"seed{seed}/summary.json").read_text()
        )
        assert (summary["seed"], summary["method"], summary["scenario"]) == (seed, "random_actions", "ts")
    # both array tasks were scheduled by this cluster's controller, on its node
    allocated = [
        line for line in (cluster.root / "slurmctld.log").read_text().splitlines() if "Allocate JobId=" in line
    ]
    assert len(allocated) == 2 and all("Partition=debug" in line for line in allocated)
    submitit = list((tmp_path / "runs/hydra/multirun").glob("*/.submitit/*_[01]/*_result.pkl"))
    assert len(submitit) == 2
    mlflow.set_tracking_uri(store)
    runs = mlflow.search_runs(search_all_experiments=True, output_format="list")
    seeds = sorted(int(r.data.params["seed"]) for r in runs if r.data.tags.get("phase") == "morl")
    assert seeds == [0, 1] and all(r.info.status == "FINISHED" for r in runs)
