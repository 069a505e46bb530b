#!/bin/bash
# After a stop has ended docs/data/ts_long.sh C (C: the commit, first argument), start it again on the same
# machine: log the gap into runs/ts-long-C/times.txt as a line `paused START/END all: ...` (START: the jobs' last
# sign of life, the newest of their err.log and checkpoints; core_time.py --log leaves the gap uncharged), then
# run ts_long.sh C in the background (finished runs are skipped, unfinished ones resume from their checkpoints).
# Run from /work/main:
#   bash docs/data/ts_long_restart.sh d4b6944
# It refuses while a job of it is alive, and on a machine without the one-commit run's GIME libraries (their
# weights, as committed in docs/data/reproduce-C/skills/gime/seed<k>/library.sha256): phase 1 differs between
# CPUs, so the GIM-MORL and random-skills runs cannot be continued on other libraries.
set -eu
C=$(git -C /work/main rev-parse --short "${1:?commit}")
R=/work/main/runs/ts-long-$C
if pgrep -f "ts_long.sh $C" >/dev/null || pgrep -f "runs_dir=$R" >/dev/null; then
  echo "ts_long.sh $C is still alive here: nothing to restart (ps aux | grep gim.cli)" >&2
  exit 1
fi
[ -d "$R" ] || { echo "no $R here: start it with docs/data/ts_long.sh $C" >&2; exit 1; }
source /work/main/docs/data/committed_libraries.sh
committed_libraries $C || exit 2
t=$(find "$R" -type f \( -name err.log -o -path '*/checkpoint/*' \) -printf '%T@\n' | sort -n | tail -1 | cut -d. -f1)
[ -n "$t" ] || { echo "no sign of ts_long.sh $C under $R: start it with docs/data/ts_long.sh $C" >&2; exit 1; }
last=$(date -u -d "@$t" +%FT%TZ) now=$(date -u +%FT%TZ)
cd /work/main
nohup setsid bash docs/data/ts_long.sh "$C" > /tmp/ts-long-$C.log 2>&1 &
sleep 5
pgrep -f "ts_long.sh $C" >/dev/null || { echo "ts_long.sh $C did not start: /tmp/ts-long-$C.log" >&2; exit 1; }
echo "paused $last/$now all: a stop ended every job; their last sign of life (err.log, checkpoints) until this restart" \
  >> "$R/times.txt"
echo "restarted ts_long.sh $C at $now (the gap from $last logged); its progress: tail -c 300 $R/err.log"
