#!/bin/bash
# Finish the one-commit run of commit C (first argument) once every job has ended, as for e11bef7 (docs/results.md,
# "The one-commit full run"): pack its records, build the report from a folder V of links to every phase-2 run
# folder but CAPQL's (and the skill libraries), and print the price from the runs' own times.  Run from /work/main:
#   bash docs/data/reproduce_finish.sh d4b6944
# The report goes to runs/report-C (report.md, report.html, figures) and into the run's MLflow store; the price
# reads the log's beside and paused lines (core_time.py --log).
set -eu
C=${1:?commit}
M=/work/main R=/work/main/runs/reproduce-$C D=/work/main/docs/data/reproduce-$C PY=/work/main/.venv/bin/python
n=$(ls $R/morl/*/*/*/seed*/summary.json 2>/dev/null | grep -vc /capql/ || true)
p=$(ls $R/skills/*/seed*/metrics.json 2>/dev/null | wc -l)
if [ "$n" -ne 420 ] || [ "$p" -ne 20 ]; then
  echo "not finished: $n of 420 phase-2 runs and $p of 20 phase-1 runs have their results" >&2
  exit 1
fi
V=$M/runs/view-$C
rm -rf "$V" && mkdir -p "$V"
ln -s "$R/skills" "$V/skills"
for d in "$R"/morl/*/*/*; do
  [ "$(basename "$d")" = capql ] && continue
  rel=${d#"$R"/}
  mkdir -p "$V/$(dirname "$rel")" && ln -s "$d" "$V/$rel"
done
cd $M
echo "beside-start $(date -u +%FT%TZ) pack and report" >> $R/times.txt
$PY docs/data/reproduce_records.py pack $R $D
MLFLOW_TRACKING_URI=sqlite:///$R/mlflow.db $PY -m gim.cli report --runs "$V" --seeds 0-9 --compare ols,tlo,im-morl \
  --out $M/runs/report-$C runs_dir=$R
echo "beside-end $(date -u +%FT%TZ) pack and report" >> $R/times.txt
cp $R/times.txt $D/times-log.txt
$PY docs/data/core_time.py $D/times.csv --records $D --log $D/times-log.txt
