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
# STABLEBC=path overrides the binary (default build/stablebc).
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
bin=${STABLEBC:-$here/build/stablebc}
work=${1:-/tmp/stablebc_resume_check}
[ -x "$bin" ] || { echo "check_resume: $bin not found; build first (sh scripts/build.sh)" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work"
grid="reproduce --all --profile quick --epochs 20 --rollouts 3 --jobs 2"
records() { find "$1" -path '*/runs/*' -name 'demos*_rep*.json' 2>/dev/null | wc -l; }
start=$(date +%s)

echo "== straight through: $grid"
$bin $grid --out "$work/whole" > "$work/whole.log"
total=$(records "$work/whole")

# Killed when `at` records exist, in the middle of whatever runs then.
for at in 7 35; do
  $bin $grid --out "$work/killed" >> "$work/killed.log" 2>&1 &
  pid=$!
  while [ "$(records "$work/killed")" -lt $at ] && kill -0 $pid 2>/dev/null; do sleep 0.2; done
  kill -9 $pid 2>/dev/null || { echo "check_resume: the run ended before $at records" >&2; exit 1; }
  wait $pid 2>/dev/null || true
  echo "== killed (SIGKILL) with $(records "$work/killed") of $total records written"
done
echo "== resumed"
$bin $grid --out "$work/killed" > "$work/resumed.log"
grep -m1 "finished;" "$work/resumed.log" || true
for task in intersection quadrotor visual air_hockey; do
  cmake -DA="$work/whole/$task" -DB="$work/killed/$task" -P "$here/scripts/compare_results.cmake"
done
echo "check_resume: passed in $(( $(date +%s) - start )) s"
