#!/bin/bash
# CAPQL beside the one-commit reproduce (issue 25 item 4): TS, both groups, 10 seeds, the default budget, from
# a frozen worktree of one commit C of this repository (CAPQL is not in e11bef7; the extension's runs,
# docs/data/drift_ts.sh, use the same commit) with the optional extra (`make test-peers` builds .venv-peers).  Its runs go into the reproduce's runs folder, so the report compares them with that run's
# GIM-MORL (same seeds, layouts, protocol); the report keeps CAPQL out of the paper's claims.
#   bash docs/data/capql_ts.sh C          # resumable: finished runs are skipped
#   CAPQL_JOBS=1 bash docs/data/capql_ts.sh C   # one run at a time (beside another job on the cores)
set -u
M=/work/main R=/work/main/runs/reproduce-e11bef7
. /work/main/docs/data/frozen_worktree.sh "${1:?commit}"
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 PYTHONPATH=$W MLFLOW_TRACKING_URI=sqlite:///$R/mlflow.db
echo "capql start $C $(date -u +%FT%TZ)" >> $R/times.txt
$M/.venv-peers/bin/python -m gim.cli morl run -m budget=default hydra/launcher=joblib ${CAPQL_JOBS:+hydra.launcher.n_jobs=$CAPQL_JOBS} scenario=ts stationary=true,false \
  method=capql seed=0,1,2,3,4,5,6,7,8,9 runs_dir=$R >> $R/capql.log 2>&1
echo "capql exit $? $(date -u +%FT%TZ)" >> $R/times.txt
