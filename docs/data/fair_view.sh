#!/bin/bash
# The paper's claims on one scenario's stationary group with every learner acting by its critic: a folder of links
# to a one-commit run's GIM-MORL, floors and oracle (RUN, a runs folder: runs/reproduce-C) and a fairness probe's
# IM-MORL, OLS and TLO (PROBE: runs/S-probe-C-method.acting_critic, docs/data/sar_probe.sh's output), then the
# report over it and its per-seed table.  The other cells are reported "missing".  Run from /work/main:
#   bash docs/data/fair_view.sh runs/reproduce-cf0140d runs/sar-probe-36b51ff-method.acting_critic sar \
#     runs/fair-sar-36b51ff docs/data/sar_fair_36b51ff_seeds.csv
# (a fresh machine: `python docs/data/reproduce_records.py unpack docs/data/X runs/X` for each records folder
# first).  The report goes to OUT/report (MLflow to a store of its own, OUT/mlflow.db).
set -eu
RUN=${1:?run folder} PROBE=${2:?probe folder} S=${3:?scenario} OUT=${4:?view folder} CSV=${5:?per-seed csv}
PY=/work/main/.venv/bin/python
for m in gim_morl random_actions random_skills oracle; do
  [ -f "$RUN/morl/$S/stationary/$m/seed9/summary.json" ] || { echo "$RUN has no finished $m on $S" >&2; exit 2; }
done
for m in im_morl ols tlo; do
  [ -f "$PROBE/morl/$S/stationary/$m/seed9/summary.json" ] || { echo "$PROBE has no finished $m on $S" >&2; exit 2; }
done
rm -rf "$OUT" && mkdir -p "$OUT/morl/$S/stationary"
ln -s "$(realpath "$RUN/skills")" "$OUT/skills"
for m in gim_morl random_actions random_skills oracle; do ln -s "$(realpath "$RUN/morl/$S/stationary/$m")" "$OUT/morl/$S/stationary/$m"; done
for m in im_morl ols tlo; do ln -s "$(realpath "$PROBE/morl/$S/stationary/$m")" "$OUT/morl/$S/stationary/$m"; done
cd /work/main
MLFLOW_TRACKING_URI=sqlite:///$OUT/mlflow.db $PY -m gim.cli report --runs "$OUT" --seeds 0-9 --compare ols,tlo,im-morl \
  --out "$OUT/report" "runs_dir=$OUT"
$PY docs/data/make_tables.py "$OUT" "$CSV"
