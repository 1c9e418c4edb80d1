#!/bin/sh
# Checks that a killed `reproduce --all` loses nothing and ends where an
# uninterrupted one ends: the quick profile's whole grid (every task, shortened
# to a few epochs and rollouts so it takes minutes) is run once straight
# through, and once killed with SIGKILL twice at different points and resumed;
# every task's run records (all fields but the timings) and summary.csv must
# be the same.
#
#   sh scripts/check_resume.sh [WORK_DIR]        (default /tmp/stablebc_resume_check)
#
# WORK_DIR is emptied first, so it must be missing, empty or made by this
# script. STABLEBC=path overrides the binary (default build/stablebc).
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
bin=${STABLEBC:-$here/build/stablebc}
work=${1:-/tmp/stablebc_resume_check}
[ -x "$bin" ] || { echo "check_resume: $bin not found; build first (sh scripts/build.sh)" >&2; exit 1; }
if [ -d "$work" ] && [ -n "$(ls -A "$work")" ] && [ ! -f "$work/.check_resume" ]; then
  echo "check_resume: $work is not empty and was not made by this script; give another WORK_DIR" >&2
  exit 1
fi
rm -rf "$work"
mkdir -p "$work"
touch "$work/.check_resume"
grid="reproduce --all --profile quick --epochs 20 --rollouts 3 --jobs 2"
records() { find "$1" -path '*/runs/*' -name 'demos*_rep*.json' 2>/dev/null | wc -l; }
start=$(date +%s)

echo "== straight through: $grid"
timeout 7200 "$bin" $grid --out "$work/whole" > "$work/whole.log"
total=$(records "$work/whole")

# Killed when `at` records exist, in the middle of whatever runs then.
for at in 7 35; do
  "$bin" $grid --out "$work/killed" >> "$work/killed.log" 2>&1 &
  pid=$!
  waited=0
  while [ "$(records "$work/killed")" -lt $at ]; do
    kill -0 $pid 2>/dev/null || { echo "check_resume: the run ended before $at records" >&2; exit 1; }
    [ $waited -lt 36000 ] || { kill -9 $pid; echo "check_resume: no progress for an hour" >&2; exit 1; }
    sleep 0.1
    waited=$((waited + 1))
  done
  kill -9 $pid
  status=0
  wait $pid || status=$?
  [ $status -eq 137 ] || { echo "check_resume: the run was not killed (exit status $status)" >&2; exit 1; }
  echo "== killed (SIGKILL) with $(records "$work/killed") of $total records written"
done
echo "== resumed"
timeout 7200 "$bin" $grid --out "$work/killed" > "$work/resumed.log"
grep -m1 "finished;" "$work/resumed.log" || true
for task in intersection quadrotor visual air_hockey; do
  cmake -DA="$work/whole/$task" -DB="$work/killed/$task" -P "$here/scripts/compare_results.cmake"
done
echo "check_resume: passed in $(( $(date +%s) - start )) s"
