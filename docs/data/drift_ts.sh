#!/bin/bash
# The extension's next step (issue 25 item 7; docs/extension.md): drift-aware GIM-MORL on TS, both groups, seeds
# 0-9, the default budget (layouts move every protocol.blocks_between_moves = 4 training blocks), two variants:
#   preference: the return streams alone, each return standardised per preference
#               (method.drift.streams=returns method.drift.return_scale=preference)
#   startview:  the start view alone (method.drift.streams=observations 'method.drift.features=[start_depth]')
# on the one-commit reproduce's GIME libraries (commit e11bef7, trained on this machine), from a frozen worktree
# of commit $C.  Each variant has its own runs folder; the reproduce's GIM-MORL TS runs (the partner: same seeds,
# libraries, layouts and preferences) are linked beside it for `gim report`.  First a check that GIM-MORL at
# commit $C gives the reproduce's numbers on TS stationary seed 0 (the partner was run at e11bef7).
#   bash docs/data/drift_ts.sh C        # resumable: finished runs are skipped
set -uf  # -f: no globbing ([start_depth] is an override, not a pattern)
C=${1:?commit}
M=/work/main W=/work/wt-$C R=/work/main/runs/reproduce-e11bef7 PY=/work/main/.venv/bin/python
cd $M
[ -d $W ] || git worktree add $W $C
cd $W
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 PYTHONPATH=$W
LIB="skills=$R/skills/gime/seed\${seed}/library"
D=/work/main/runs/drift-$C
mkdir -p $D/check $D/preference $D/startview
echo "drift start $C $(date -u +%FT%TZ)" >> $D/times.txt
MLFLOW_TRACKING_URI=sqlite:///$D/check/mlflow.db $PY -m gim.cli morl run budget=default scenario=ts \
  stationary=true method=gim_morl seed=0 "$LIB" runs_dir=$D/check >> $D/out.log 2>> $D/err.log
$PY - "$D/check/morl/ts/stationary/gim_morl/seed0/summary.json" \
  "$R/morl/ts/stationary/gim_morl/seed0/summary.json" >> $D/times.txt <<'EOF'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
same = a["sum_of_median_rewards"] == b["sum_of_median_rewards"] and a["median_scalarised"] == b["median_scalarised"]
print(f"check gim_morl ts stationary seed0: {a['sum_of_median_rewards']} here, {b['sum_of_median_rewards']} at e11bef7: "
      f"{'identical' if same else 'DIFFERENT'}")
EOF
for variant in preference startview; do
  case $variant in
    preference) args="method.drift.streams=returns method.drift.return_scale=preference" ;;
    startview) args="method.drift.streams=observations method.drift.features=[start_depth]" ;;
  esac
  V=$D/$variant
  MLFLOW_TRACKING_URI=sqlite:///$V/mlflow.db $PY -m gim.cli morl run -m budget=default hydra/launcher=joblib \
    scenario=ts stationary=true,false method=gim_morl_drift $args seed=0,1,2,3,4,5,6,7,8,9 "$LIB" runs_dir=$V \
    >> $D/out.log 2>> $D/err.log
  echo "$variant exit $? $(date -u +%FT%TZ)" >> $D/times.txt
  for g in stationary nonstationary; do
    [ -e $V/morl/ts/$g/gim_morl ] || ln -s $R/morl/ts/$g/gim_morl $V/morl/ts/$g/gim_morl
  done
done
