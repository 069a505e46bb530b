#!/bin/bash
# The one-commit reproduce, ordered for machines that do not outlive a working day: the GIME libraries
# (7 MB each) stay on the machine that trained them, so every phase-2 run that reads one (gim_morl,
# random_skills) runs right after phase 1, seed by seed, on that machine.  Then the rest of `make reproduce`
# (run.sh, which skips every finished run).  The same commit (e11bef7), overrides and jobs as the reproduce's
# own sweeps; only their order differs, and each run is seeded on its own.
W=/work/wt-e11bef7 R=/work/main/runs/reproduce-e11bef7 PY=/work/main/.venv/bin/python
cd $W
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 PYTHONPATH=$W MLFLOW_TRACKING_URI=sqlite:///$R/mlflow.db
# wait for phase 1 (run.sh's first stage) to finish its 20 libraries, each logged to MLflow, then stop run.sh
# before phase 2
until grep -q "phase 1: 20 of 20 skill runs finished" $R/err.log; do sleep 20; done
pg=$(ps -o pgid= -p "$(pgrep -f 'gim.cli reproduce' | head -1)" | tr -d ' ')
[ -n "$pg" ] && kill -TERM -- -"$pg"   # run.sh, the reproduce and its joblib workers: one process group
while pgrep -f "gim.cli reproduce|LokyProcess" > /dev/null; do sleep 5; done
echo "libraries-first $(date -u +%FT%TZ)" >> $R/times.txt
for k in $(seq 0 9); do
  $PY -m gim.cli morl run -m budget=default hydra/launcher=joblib scenario=sar,ts,rg stationary=true,false \
    method=gim_morl,random_skills seed=$k skills=$R/skills/gime/seed$k/library runs_dir=$R \
    >> $R/out.log 2>> $R/err.log
  echo "seed $k libraries-first exit $? $(date -u +%FT%TZ)" >> $R/times.txt
done
bash $R/run.sh
