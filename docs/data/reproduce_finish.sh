#!/bin/bash
# Finish the one-commit run of commit C (first argument) once every job has ended, as for e11bef7 (docs/results.md,
# "The one-commit full run"): pack its records, build the report from a folder V of links to every phase-2 run
# folder but CAPQL's (and the skill libraries), and print the price from the runs' own times.  Run from /work/main:
#   bash docs/data/reproduce_finish.sh d4b6944
# With a second argument P (an earlier one-commit run whose records are packed under docs/data/reproduce-P), it
# also checks the runs that read no library against P's byte for byte (same_records.py; kept as same-P.txt) and
# compares GIM-MORL's runs with P's (`gim compare`; kept as compare-P.md):
#   bash docs/data/reproduce_finish.sh cf0140d d4b6944
# The report goes to runs/report-C (report.md, report.html, figures) and into the run's MLflow store; the price
# reads the log's beside and paused lines (core_time.py --log) and is kept as docs/data/reproduce-C/price.txt.
set -eu
C=${1:?commit}
M=/work/main R=/work/main/runs/reproduce-$C D=/work/main/docs/data/reproduce-$C PY=/work/main/.venv/bin/python
n=$(ls $R/morl/*/*/*/seed*/summary.json 2>/dev/null | grep -vc /capql/ || true)
p=$(ls $R/skills/*/seed*/metrics.json 2>/dev/null | wc -l)
if [ "$n" -ne 420 ] || [ "$p" -ne 20 ] || ! grep -q '^rest exit' $R/times.txt; then
  echo "not finished: $n of 420 phase-2 runs and $p of 20 phase-1 runs have their results" \
    "(and the continue script's last line, 'rest exit', is $(grep -c '^rest exit' $R/times.txt) times in the log)" >&2
  exit 1
fi
[ -z "$(git -C $M status --porcelain -- gim conf)" ] || { echo "the report's code (gim/, conf/) has changes: commit them" >&2; exit 1; }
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
echo "the report from commit $(git -C $M rev-parse --short HEAD)" | tee $M/runs/report-$C.commit
MLFLOW_TRACKING_URI=sqlite:///$R/mlflow.db $PY -m gim.cli report --runs "$V" --seeds 0-9 --compare ols,tlo,im-morl \
  --out $M/runs/report-$C runs_dir=$R
echo "beside-end $(date -u +%FT%TZ) pack and report" >> $R/times.txt
cp $R/times.txt $D/times-log.txt
$PY docs/data/core_time.py $D/times.csv --records $D --log $D/times-log.txt | tee $D/price.txt
n=$(( $(wc -l < $D/times.csv) - 1 ))
[ "$n" -ge 440 ] || echo "times.csv holds $n runs, not 440: a run whose MLflow record is not FINISHED is left out" >&2
P=${2:-}
if [ -n "$P" ]; then
  $PY docs/data/same_records.py $M/docs/data/reproduce-$P $R im_morl ols tlo oracle random_actions | tee $D/same-$P.txt \
    | tail -1
  $PY -m gim.cli compare $M/docs/data/reproduce-$P $D --method gim_morl | tee $D/compare-$P.md
fi
