#!/bin/bash
# SAR stationary at the named budget `long` (240 training episodes), from the frozen worktree of commit C (first
# argument) with the GIME libraries of C's one-commit run, as docs/data/ts_long.sh does for TS: does GIM-MORL beat
# the random-actions floor on SAR stationary with 2.7x default's training (issue 21's done-when)?  The methods are
# the second argument (comma-separated; default: all seven of make reproduce).  With GIM-MORL, the two floors and
# the oracle alone it answers GIM-MORL's floor check only, which compares it with methods that do not train; the
# paper's claims between learners need every learner at the same budget.  A GIM-MORL run took 5.7 core-minutes
# here (1.43x default's 4.0); IM-MORL, OLS and TLO about 5.6-6.7 each by that ratio.
# Resumable: finished runs are skipped, unfinished ones resume from their checkpoints.  Run from /work/main:
#   nohup bash docs/data/sar_long.sh d4b6944 gim_morl,random_skills,random_actions,oracle > /tmp/sar-long.log 2>&1 &
# Then pack and report:
#   python docs/data/reproduce_records.py pack runs/sar-long-C docs/data/sar-long-C
#   MLFLOW_TRACKING_URI=sqlite:///runs/sar-long-C/mlflow.db .venv/bin/gim report --runs runs/sar-long-C \
#     --seeds 0-9 --out runs/report-sar-long-C runs_dir=runs/sar-long-C
set -u
source /work/main/docs/data/frozen_worktree.sh "${1:?commit}" || exit 1
METHODS=${2:-gim_morl,im_morl,ols,tlo,oracle,random_skills,random_actions}
M=/work/main L=/work/main/runs/reproduce-$C/skills/gime R=/work/main/runs/sar-long-$C PY=/work/main/.venv/bin/python
source $M/docs/data/committed_libraries.sh
committed_libraries $C || exit 2
mkdir -p $R
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 PYTHONPATH=$W MLFLOW_TRACKING_URI=sqlite:///$R/mlflow.db
echo "sar-long start $C $METHODS $(date -u +%FT%TZ)" >> $R/times.txt
$PY -m gim.cli morl run -m budget=long hydra/launcher=joblib scenario=sar stationary=true \
  method=$METHODS seed=0,1,2,3,4,5,6,7,8,9 \
  "skills=$L/seed\${seed}/library" runs_dir=$R >> $R/out.log 2>> $R/err.log
echo "sar-long exit $? $(date -u +%FT%TZ)" >> $R/times.txt
