#!/bin/bash
# The one-commit full reproduce at the default budget with the skill rewards' version 2, from a frozen
# worktree /work/wt-C of commit C (first argument), main's virtual environment, output under
# /work/main/runs/reproduce-C.  Phase 1's ten GIME libraries first (the behaviour check's bar: docs/results.md),
# then docs/data/reproduce_v2_continue.sh (each library's runs first, the random sampler's libraries, the rest:
# make reproduce's jobs in another order; finished runs are skipped).
# `bash docs/data/reproduce_v2.sh C gime` stops after the GIME libraries.  Rerun to resume.
set -u
source /work/main/docs/data/frozen_worktree.sh "${1:?commit}" || exit 1
R=/work/main/runs/reproduce-$C PY=/work/main/.venv/bin/python
mkdir -p $R
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 PYTHONPATH=$W MLFLOW_TRACKING_URI=sqlite:///$R/mlflow.db
echo "start $(date -u +%FT%TZ) commit $C" >> $R/times.txt
$PY -m gim.cli skills train -m budget=default hydra/launcher=joblib seed=0,1,2,3,4,5,6,7,8,9 sampler=gime \
  runs_dir=$R >> $R/out.log 2>> $R/err.log
echo "gime libraries exit $? $(date -u +%FT%TZ)" >> $R/times.txt
[ "${2:-all}" = gime ] && exit 0
bash /work/main/docs/data/reproduce_v2_continue.sh $C  # the libraries' runs first, then the rest (as make reproduce's jobs)
