#!/bin/bash
# After a stop has ended the one-commit run of commit C (first argument), start it again: log the gap, then run
# docs/data/reproduce_v2_continue.sh C in the background (finished runs are skipped, unfinished ones resume from
# their checkpoints).  Run from /work/main (after `make install` on a fresh machine):
#   bash docs/data/reproduce_restart.sh d4b6944
# It refuses while a job of the run is still alive.  The gap goes into runs/reproduce-C/times.txt as a line
#   paused START/END all: ...
# that core_time.py --log leaves uncharged.  START is the run's last sign of life on this machine: the newest
# file under runs/reproduce-C but its hand-edited times.txt (the jobs' err.log is written every block).  On a
# fresh machine, where that folder is gone (or holds a log without the committed history), the committed log
# docs/data/reproduce-C/times-log.txt is first copied back in front of it, so that the next
# `cp times.txt times-log.txt` keeps the history, and START is the newest time in the committed log (about the
# last pack): an upper bound on the gap, since unpacked work done after it is lost and redone.
set -eu
C=${1:?commit}
M=/work/main R=/work/main/runs/reproduce-$C D=/work/main/docs/data/reproduce-$C
if pgrep -f "reproduce_v2_continue.sh $C" >/dev/null || pgrep -f "runs_dir=$R" >/dev/null; then
  echo "the run of $C is still alive here: nothing to restart (ps aux | grep gim.cli)" >&2
  exit 1
fi
stamp() { date -u -d "@$1" +%FT%TZ; }
newest_here() {  # the newest file under R but the hand-edited log, as an ISO time (empty: none)
  local t
  t=$([ -d "$R" ] && find "$R" -type f ! -name times.txt ! -name times.txt.new -printf '%T@\n' | sort -n | tail -1 \
    | cut -d. -f1)
  [ -z "$t" ] || stamp "$t"
}
here=$(newest_here)
if [ -f "$D/times-log.txt" ] && ! grep -qxF -e "$(head -1 "$D/times-log.txt")" "$R/times.txt" 2>/dev/null; then
  logged=$(grep -o '20[0-9][0-9]-[0-9-]*T[0-9:]*Z' "$D/times-log.txt" | sort | tail -1 || true)
  last=$(printf '%s\n' "$logged" "$here" | sort | tail -1)  # work done here since the last pack is not a gap
  mkdir -p "$R"
  { cat "$D/times-log.txt"; cat "$R/times.txt" 2>/dev/null || true; } > "$R/times.txt.new"
  mv "$R/times.txt.new" "$R/times.txt"
  where="the committed log's newest time or the newest file here, the later; the log's history copied back first"
else
  last=$here
  where="the newest file under $R"
fi
[ -n "$last" ] || { echo "no sign of the run of $C here or in $D: start it with docs/data/reproduce_v2.sh" >&2; exit 1; }
now=$(date -u +%FT%TZ)
echo "paused $last/$now all: a stop ended every job; the run's last sign of life ($where) until this restart" \
  >> "$R/times.txt"
cd $M
nohup setsid bash docs/data/reproduce_v2_continue.sh "$C" > /tmp/continue-$C.log 2>&1 &
echo "restarted the run of $C at $now (the gap from $last logged); its progress: tail -c 300 $R/err.log"
