#!/bin/bash
# The one-commit full reproduce at the default budget: frozen worktree /work/wt-e11bef7 (commit e11bef7),
# main's virtual environment, output under /work/main/runs/reproduce-e11bef7.  Rerun to resume (finished runs are skipped).
cd /work/wt-e11bef7
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 PYTHONPATH=/work/wt-e11bef7
export MLFLOW_TRACKING_URI=sqlite:////work/main/runs/reproduce-e11bef7/mlflow.db
echo "start $(date -u +%FT%TZ)" >> /work/main/runs/reproduce-e11bef7/times.txt
/work/main/.venv/bin/python -m gim.cli reproduce budget=default runs_dir=/work/main/runs/reproduce-e11bef7 >> /work/main/runs/reproduce-e11bef7/out.log 2>> /work/main/runs/reproduce-e11bef7/err.log
echo "exit $? $(date -u +%FT%TZ)" >> /work/main/runs/reproduce-e11bef7/times.txt
