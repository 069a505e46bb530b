#!/bin/bash
# Continue the one-commit reproduce with the skill rewards' version 2 (commit C, first argument; docs/results.md,
# "The skill rewards' version 2") on this machine or a fresh one, from the records committed under
# docs/data/reproduce-C.  Run from /work/main after `make install`; it makes the frozen worktree /work/wt-C if it
# is missing.  The jobs are make reproduce's own (the same overrides), in three parts, as for e11bef7
# (docs/data/reproduce_e11bef7_continue.sh):
#   1. phase 1 for every GIME seed whose library-reading runs did not all finish on the machine that trained its
#      library (its records are then not packed; phase 1 differs between CPUs);
#   2. each GIME seed's GIM-MORL and random-skills runs, seed by seed, on its library (finished runs are skipped);
#   3. the random sampler's libraries, then the methods that read no library (IM-MORL, OLS, TLO, the oracle,
#      random actions; `make reproduce`'s overrides, skills= included, which they do not read).
# Not `gim reproduce` itself: its sweeps check every job's library first, and a packed seed's library weights
# are not carried to a fresh machine (only its records are).
# `bash docs/data/reproduce_v2_continue.sh C libraries` stops after part 2.  Then pack:
#   python docs/data/reproduce_records.py pack runs/reproduce-C docs/data/reproduce-C
set -u
source /work/main/docs/data/frozen_worktree.sh "${1:?commit}" || exit 1
M=/work/main R=/work/main/runs/reproduce-$C D=/work/main/docs/data/reproduce-$C PY=/work/main/.venv/bin/python
mkdir -p $R
[ -d $D ] && (cd $M && $PY docs/data/reproduce_records.py unpack $D $R --phase1)
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 PYTHONPATH=$W MLFLOW_TRACKING_URI=sqlite:///$R/mlflow.db
redo=$(for k in $(seq 0 9); do [ -f $D/skills/gime/seed$k/metrics.json ] || echo $k; done | paste -sd, -)
echo "continue $(date -u +%FT%TZ) GIME seeds to run or finish here: ${redo:-none}" >> $R/times.txt
if [ -n "$redo" ]; then
  $PY -m gim.cli skills train -m budget=default hydra/launcher=joblib seed=$redo sampler=gime runs_dir=$R \
    >> $R/out.log 2>> $R/err.log
  for k in ${redo//,/ }; do
    $PY -m gim.cli morl run -m budget=default hydra/launcher=joblib scenario=sar,ts,rg stationary=true,false \
      method=gim_morl,random_skills seed=$k skills=$R/skills/gime/seed$k/library runs_dir=$R \
      >> $R/out.log 2>> $R/err.log
    echo "seed $k libraries-first exit $? $(date -u +%FT%TZ)" >> $R/times.txt
  done
fi
[ "${2:-all}" = libraries ] && exit 0
$PY -m gim.cli skills train -m budget=default hydra/launcher=joblib seed=0,1,2,3,4,5,6,7,8,9 sampler=random \
  runs_dir=$R >> $R/out.log 2>> $R/err.log
$PY -m gim.cli morl run -m budget=default hydra/launcher=joblib scenario=sar,ts,rg stationary=true,false \
  method=im_morl,ols,tlo,oracle,random_actions seed=0,1,2,3,4,5,6,7,8,9 \
  'skills=${runs_dir}/skills/gime/seed${seed}/library' runs_dir=$R >> $R/out.log 2>> $R/err.log
echo "rest exit $? $(date -u +%FT%TZ)" >> $R/times.txt
