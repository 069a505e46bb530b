#!/bin/bash
# A probe of GIM-MORL on SAR stationary at `default`, from the frozen worktree of commit C (first argument) with
# the GIME libraries of C's one-commit run, under a variant of the rules (the remaining arguments: Hydra overrides,
# e.g. protocol.test_learning=false): a diagnostic beside the one-commit run, not a result of the comparison (only
# the methods named run; every other method's records are the one-commit run's).  Its records go to
# runs/sar-probe-C-LABEL (LABEL: the overrides, joined).  METHODS (default gim_morl) names other methods, e.g. the
# floors and the oracle under the same variant, so that they play the same episodes.  Resumable.  Run from /work/main:
#   nohup bash docs/data/sar_probe.sh d4b6944 protocol.test_learning=false > /tmp/sar-probe.log 2>&1 &
# BUDGET (default: default) picks another budget; its name then leads LABEL.  SCENARIO (default sar) picks another
# scenario: records in runs/SCENARIO-probe-C-LABEL.  LIBS (default C) takes the libraries of another commit's
# one-commit run, for code committed after it (e.g. an option that run did not have; phase 1 unchanged); methods that
# read no library (IM-MORL, OLS, TLO, the oracle, random actions) run without it.  Records packed under
# docs/data/SCENARIO-probe-C-LABEL (reproduce_records.py pack) are unpacked first, so a fresh machine resumes there.
set -u
source /work/main/docs/data/frozen_worktree.sh "${1:?commit}" || exit 1
shift
[ $# -gt 0 ] || { echo "name the variant's overrides" >&2; exit 2; }
B=${BUDGET:-default} S=${SCENARIO:-sar} K=${LIBS:-$C}
LABEL=$([ "$B" = default ] || echo -n "$B-")$(echo "$*" | tr -c 'A-Za-z0-9._\n-' '_')
M=/work/main L=/work/main/runs/reproduce-$K/skills/gime R=/work/main/runs/$S-probe-$C-$LABEL PY=/work/main/.venv/bin/python
D=/work/main/docs/data/$(basename "$R")
# only the methods whose class reads a library (`uses_skills`: GIM-MORL, random skills) need one here
reads=$(PYTHONPATH=$W $PY -c "import sys; from gim.morl.methods import method_class
print(any(method_class(m).uses_skills for m in sys.argv[1].split(',')))" "${METHODS:-gim_morl}") || exit 2
if [ "$reads" = True ]; then
  source $M/docs/data/committed_libraries.sh
  committed_libraries $K || exit 2
fi
mkdir -p "$R"
# on a fresh machine, the records packed so far (finished runs are then skipped; unfinished ones start again)
[ -d "$D" ] && (cd $M && $PY docs/data/reproduce_records.py unpack "$D" "$R")
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 PYTHONPATH=$W MLFLOW_TRACKING_URI=sqlite:///$R/mlflow.db
echo "$S-probe start $C (libraries $K) $* $(date -u +%FT%TZ)" >> "$R/times.txt"
$PY -m gim.cli morl run -m budget=$B hydra/launcher=joblib scenario=$S stationary=true method=${METHODS:-gim_morl} \
  seed=0,1,2,3,4,5,6,7,8,9 "skills=$L/seed\${seed}/library" "runs_dir=$R" "$@" >> "$R/out.log" 2>> "$R/err.log"
echo "$S-probe exit $? $(date -u +%FT%TZ)" >> "$R/times.txt"
