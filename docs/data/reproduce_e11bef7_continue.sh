#!/bin/bash
# Continue the one-commit reproduce (commit e11bef7) on a fresh machine from the records committed under
# docs/data/reproduce-e11bef7 (docs/results.md, "The one-commit full run").  Run from /work/main after
# `make install`; it makes the frozen worktree if it is missing.  The jobs are make reproduce's own (the same
# overrides), in three parts:
#   1. phase 1 for every GIME seed whose library-reading runs did not all finish on the machine that trained
#      its library (the random sampler's records and the finished seeds' are restored, so phase 1 skips them);
#   2. those seeds' GIM-MORL and random-skills runs, seed by seed, on the library just trained;
#   3. the methods that read no library (finished runs are skipped).
# `bash reproduce_e11bef7_continue.sh libraries` stops after part 2.  Then pack again: python docs/data/reproduce_records.py pack runs/reproduce-e11bef7 docs/data/reproduce-e11bef7
set -u
M=/work/main W=/work/wt-e11bef7 R=/work/main/runs/reproduce-e11bef7 PY=/work/main/.venv/bin/python
cd $M
[ -d $W ] || git worktree add $W e11bef7
mkdir -p $R
$PY docs/data/reproduce_records.py unpack docs/data/reproduce-e11bef7 $R --phase1
redo=$(for k in $(seq 0 9); do [ -f docs/data/reproduce-e11bef7/skills/gime/seed$k/metrics.json ] || echo $k; done | paste -sd, -)
cd $W
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 PYTHONPATH=$W MLFLOW_TRACKING_URI=sqlite:///$R/mlflow.db
echo "continue $(date -u +%FT%TZ) redo GIME seeds: ${redo:-none}" >> $R/times.txt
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
[ "${1:-all}" = libraries ] && exit 0
$PY -m gim.cli morl run -m budget=default hydra/launcher=joblib scenario=sar,ts,rg stationary=true,false \
  method=im_morl,ols,tlo,oracle,random_actions seed=0,1,2,3,4,5,6,7,8,9 \
  'skills=${runs_dir}/skills/gime/seed${seed}/library' runs_dir=$R >> $R/out.log 2>> $R/err.log
echo "rest exit $? $(date -u +%FT%TZ)" >> $R/times.txt
