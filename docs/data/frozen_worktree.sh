# Sourced by the measurement scripts: cd into a frozen worktree /work/wt-C of commit C (its first argument), made
# from /work/main when missing; sets C and W, and exits when the worktree is not at that commit.
cd /work/main || exit 1
C=$(git rev-parse --short "${1:?commit}") || exit 1
W=/work/wt-$C
[ -d $W ] || git worktree add --detach $W $C || exit 1
cd $W || exit 1
[ "$(git rev-parse --short HEAD)" = "$C" ] || { echo "$W is not at $C" >&2; exit 1; }
