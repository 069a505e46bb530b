#!/bin/bash
# CAPQL beside the one-commit reproduce (issue 25 item 4): TS, both groups, 10 seeds, the default budget, from
# one commit of this repository (CAPQL is not in e11bef7) with the optional extra (`make test-peers` builds
# .venv-peers).  Its runs go into the reproduce's runs folder, so the report compares them with that run's
# GIM-MORL (same seeds, layouts, protocol); the report keeps CAPQL out of the paper's claims.
#   bash docs/data/capql_ts.sh            # resumable: finished runs are skipped
set -u
M=/work/main R=/work/main/runs/reproduce-e11bef7
cd $M
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 MLFLOW_TRACKING_URI=sqlite:///$R/mlflow.db
echo "capql start $(git rev-parse --short HEAD) $(date -u +%FT%TZ)" >> $R/times.txt
.venv-peers/bin/gim morl run -m budget=default hydra/launcher=joblib scenario=ts stationary=true,false \
  method=capql seed=0,1,2,3,4,5,6,7,8,9 runs_dir=$R >> $R/capql.log 2>&1
echo "capql exit $? $(date -u +%FT%TZ)" >> $R/times.txt
