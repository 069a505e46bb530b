#!/bin/bash
# The extension's next step (issue 25 item 7; docs/extension.md): drift-aware GIM-MORL on TS, both groups, seeds
# 0-9, the default budget (layouts move every protocol.blocks_between_moves = 4 training blocks), two variants:
#   preference: the return streams alone, each return standardised per preference
#               (method.drift.streams=returns method.drift.return_scale=preference)
#   startview:  the start view alone (method.drift.streams=observations 'method.drift.features=[start_depth]')
#   startview_ph: the start view alone with Page-Hinkley at threshold 0.5 (method.drift.detector=page_hinkley
#               method.drift.ph_threshold=0.5: the smallest threshold tried, of 8, 1, 0.5, 0.25, 0.1, that raised
#               no alarm in the stationary group when startview's recorded start-view streams were replayed through
#               it; docs/extension.md)
# on the one-commit reproduce's GIME libraries (commit e11bef7, trained on this machine), from a frozen worktree
# of commit C.  Each variant has its own runs folder with GIM-MORL's TS runs linked beside it for `gim report`
# (the partner: same seeds, libraries, layouts and preferences).  The partner is the reproduce's own GIM-MORL
# (commit e11bef7) when GIM-MORL at commit C plays seed 0 of both groups exactly as it did (every row of
# episodes.csv); otherwise GIM-MORL is run again at commit C for every seed and that is the partner.
#   bash docs/data/drift_ts.sh C [VARIANTS]   # default "preference startview"; resumable: finished runs are skipped
set -uf  # -f: no globbing ([start_depth] is an override, not a pattern)
M=/work/main R=/work/main/runs/reproduce-e11bef7 PY=/work/main/.venv/bin/python
. /work/main/docs/data/frozen_worktree.sh "${1:?commit}"
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 PYTHONPATH=$W
LIB="skills=$R/skills/gime/seed\${seed}/library"
D=/work/main/runs/drift-$C
mkdir -p $D/check
for variant in ${2:-preference startview}; do mkdir -p $D/$variant; done
echo "drift start $C $(date -u +%FT%TZ)" >> $D/times.txt
MLFLOW_TRACKING_URI=sqlite:///$D/check/mlflow.db $PY -m gim.cli morl run -m budget=default hydra/launcher=joblib \
  scenario=ts stationary=true,false method=gim_morl seed=0 "$LIB" runs_dir=$D/check >> $D/out.log 2>> $D/err.log
if $PY - $D/check $R >> $D/times.txt 2>> $D/err.log <<'EOF'
import sys
from pathlib import Path
import pandas as pd
here, there = (Path(p) for p in sys.argv[1:])
same = True
for g in ("stationary", "nonstationary"):
    a, b = (pd.read_csv(p / "morl/ts" / g / "gim_morl/seed0/episodes.csv") for p in (here, there))
    ok = a.equals(b)
    same &= ok
    print(f"check gim_morl ts {g} seed0 episodes.csv: {'identical' if ok else 'DIFFERENT'} to e11bef7's "
          f"(sum of scalarised test returns {a[a.phase == 'test'].scalarised.sum():.2f} here, "
          f"{b[b.phase == 'test'].scalarised.sum():.2f} there)")
sys.exit(0 if same else 1)
EOF
then
  P=$R
else
  P=$D/partner
  mkdir -p $P
  MLFLOW_TRACKING_URI=sqlite:///$P/mlflow.db $PY -m gim.cli morl run -m budget=default hydra/launcher=joblib \
    scenario=ts stationary=true,false method=gim_morl seed=0,1,2,3,4,5,6,7,8,9 "$LIB" runs_dir=$P \
    >> $D/out.log 2>> $D/err.log
  echo "partner (GIM-MORL at $C) exit $? $(date -u +%FT%TZ)" >> $D/times.txt
fi
echo "partner $P" >> $D/times.txt
for g in nonstationary stationary; do  # the moving group first: detection and its reward
  for variant in ${2:-preference startview}; do
    case $variant in
      preference) args="method.drift.streams=returns method.drift.return_scale=preference" ;;
      startview) args="method.drift.streams=observations method.drift.features=[start_depth]" ;;
      startview_ph) args="method.drift.streams=observations method.drift.features=[start_depth]
        method.drift.detector=page_hinkley method.drift.ph_threshold=0.5" ;;
    esac
    V=$D/$variant
    MLFLOW_TRACKING_URI=sqlite:///$V/mlflow.db $PY -m gim.cli morl run -m budget=default hydra/launcher=joblib \
      scenario=ts stationary=$([ $g = stationary ] && echo true || echo false) method=gim_morl_drift $args \
      seed=0,1,2,3,4,5,6,7,8,9 "$LIB" runs_dir=$V >> $D/out.log 2>> $D/err.log
    echo "$variant $g exit $? $(date -u +%FT%TZ)" >> $D/times.txt
    mkdir -p $V/morl/ts/$g
    [ -e $V/morl/ts/$g/gim_morl ] || ln -s $P/morl/ts/$g/gim_morl $V/morl/ts/$g/gim_morl
  done
done
