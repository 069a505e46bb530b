#!/bin/bash
# TS in both groups at the named budget `long` (240 training episodes), from the frozen worktree of commit C (first
# argument) with the GIME libraries of C's one-commit run (runs/reproduce-C/skills/gime/seed<k>/library), for
# every method make reproduce runs: issue 21's "a named budget that does", for the learners that do not beat both
# floors on TS at `default`.  Phase 1 is the same at both budgets (conf/budget/long.yaml), so the libraries serve.
# Resumable: finished runs are skipped, unfinished ones resume from their checkpoints.  Run from /work/main,
# after the one-commit run has finished (both cores are its):
#   nohup bash docs/data/ts_long.sh d4b6944 > /tmp/ts-long.log 2>&1 &
# Then pack and report:
#   python docs/data/reproduce_records.py pack runs/ts-long-C docs/data/ts-long-C
#   MLFLOW_TRACKING_URI=sqlite:///runs/ts-long-C/mlflow.db .venv/bin/gim report --runs runs/ts-long-C \
#     --seeds 0-9 --compare ols,tlo,im-morl --out runs/report-ts-long-C runs_dir=runs/ts-long-C
set -u
source /work/main/docs/data/frozen_worktree.sh "${1:?commit}" || exit 1
M=/work/main L=/work/main/runs/reproduce-$C/skills/gime R=/work/main/runs/ts-long-$C PY=/work/main/.venv/bin/python
source $M/docs/data/committed_libraries.sh
committed_libraries $C || exit 2
mkdir -p $R
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 PYTHONPATH=$W MLFLOW_TRACKING_URI=sqlite:///$R/mlflow.db
echo "ts-long start $C $(date -u +%FT%TZ)" >> $R/times.txt
$PY -m gim.cli morl run -m budget=long hydra/launcher=joblib scenario=ts stationary=true,false \
  method=gim_morl,im_morl,ols,tlo,oracle,random_skills,random_actions seed=0,1,2,3,4,5,6,7,8,9 \
  "skills=$L/seed\${seed}/library" runs_dir=$R >> $R/out.log 2>> $R/err.log
echo "ts-long exit $? $(date -u +%FT%TZ)" >> $R/times.txt
