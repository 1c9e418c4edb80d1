#!/bin/sh
# The faults a unit test cannot make: a full disk under `report` and an
# address-space limit under `train`. Each case says what it expects and
# whether it got it; the script fails if any case does not hold.
#
#   sh scripts/check_faults.sh [WORK_DIR]     (default /tmp/stablebc_faults; the
#                                             full-disk cases need root, for a tmpfs)
#
# STABLEBC=path overrides the binary (default build/stablebc).
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
bin=${STABLEBC:-$here/build/stablebc}
work=${1:-/tmp/stablebc_faults}
[ -x "$bin" ] || { echo "check_faults: $bin not found; build first (sh scripts/build.sh)" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work"
failed=0
verdict() {  # verdict NAME CONDITION-EXIT-CODE DETAIL
  if [ "$2" -eq 0 ]; then echo "  holds: $1"; else echo "  FAILS: $1 ($3)"; failed=1; fi
}

echo "== a small results folder to report on"
"$bin" reproduce --task intersection --demos 2 --reps 2 --algs bc,stable_bc --epochs 50 --rollouts 3 \
  --out "$work/results/intersection" > "$work/reproduce.log"
"$bin" report --from "$work/results" > "$work/report.log"
good=$(wc -c < "$work/results/figures/intersection.png")
echo "  the report's figure: $good bytes"

if [ "$(id -u)" -eq 0 ]; then
  for free_kb in 4 28 0; do
    echo "== report on a full disk: a 4 MB tmpfs with $free_kb kB free"
    mnt="$work/tmpfs_$free_kb"
    mkdir -p "$mnt"
    mount -t tmpfs -o size=4m tmpfs "$mnt"
    cp -r "$work/results" "$mnt/results"
    rm -f "$mnt/results/report.md" "$mnt/results/report.html"
    before=$(md5sum < "$mnt/results/figures/intersection.png")
    # Fill the disk to the kilobyte.
    dd if=/dev/zero of="$mnt/fill" bs=1k count=4096 2>/dev/null || true
    [ "$free_kb" -eq 0 ] || { rm -f "$mnt/fill"; avail=$(df -k --output=avail "$mnt" | tail -1);
      dd if=/dev/zero of="$mnt/fill" bs=1k count=$((avail - free_kb)) 2>/dev/null || true; }
    set +e
    "$bin" report --from "$mnt/results" > "$work/full_$free_kb.out" 2> "$work/full_$free_kb.err"
    rc=$?
    set -e
    after=$(md5sum < "$mnt/results/figures/intersection.png")
    echo "  exit $rc: $(cat "$work/full_$free_kb.err")"
    verdict "report exits non-zero" "$([ $rc -ne 0 ]; echo $?)" "exit $rc"
    verdict "the error gives the reason" "$(grep -q -e 'No space left on device' -e 'truncated PNG' \
      "$work/full_$free_kb.err"; echo $?)" "$(cat "$work/full_$free_kb.err")"
    verdict "the old figure is unchanged" "$([ "$before" = "$after" ]; echo $?)" "it changed"
    leftovers=$(find "$mnt/results" -name '*.tmp[0-9]*' | wc -l)
    verdict "no temporary is left" "$([ "$leftovers" -eq 0 ]; echo $?)" "$leftovers left"
    umount "$mnt"
  done
  echo "== report on a read-only folder"
  cp -r "$work/results" "$work/ro_src"
  mkdir -p "$work/ro"
  mount --bind "$work/ro_src" "$work/ro"
  mount -o remount,bind,ro "$work/ro"
  set +e
  "$bin" report --from "$work/ro" > /dev/null 2> "$work/ro.err"
  rc=$?
  set -e
  umount "$work/ro"
  echo "  exit $rc: $(cat "$work/ro.err")"
  verdict "exit 1 naming the reason" "$([ $rc -eq 1 ] && grep -q 'Read-only file system' "$work/ro.err"; echo $?)" \
    "exit $rc"
else
  echo "== report on a full disk and a read-only folder: skipped (mounting needs root)"
fi

echo "== report with few file descriptors (ulimit -n 10)"
set +e
sh -c "ulimit -n 10; exec '$bin' report --from '$work/results'" > /dev/null 2> "$work/fds.err"
rc=$?
set -e
echo "  exit $rc: $(cat "$work/fds.err")"
verdict "it reports, or names the reason" "$([ $rc -eq 0 ] || grep -q 'Too many open files' "$work/fds.err"; echo $?)" \
  "exit $rc"

echo "== train under an address-space limit (ulimit -v 1000000): an error, not a spin"
"$bin" collect --task intersection --demos 5 --out "$work/d5.csv" > /dev/null
set +e
timeout 120 sh -c "ulimit -v 1000000; exec '$bin' train --data '$work/d5.csv' --epochs 5 --log-every 0 \
  --out '$work/limited'" > "$work/ulimit.out" 2> "$work/ulimit.err"
rc=$?
set -e
echo "  exit $rc: $(cat "$work/ulimit.err")"
verdict "train ends on its own (timeout 120 s)" "$([ $rc -ne 124 ]; echo $?)" "it was still running"
verdict "exit code 1 with the limit named" "$([ $rc -eq 1 ] && grep -q 'ulimit -v' "$work/ulimit.err"; echo $?)" \
  "exit $rc"
set +e
timeout 300 sh -c "ulimit -v 4000000; exec '$bin' train --data '$work/d5.csv' --epochs 5 --log-every 0 \
  --out '$work/roomy'" > "$work/roomy.out" 2>&1
rc=$?
set -e
verdict "with 4 GB of address space it trains" "$rc" "exit $rc: $(tail -1 "$work/roomy.out")"

[ "$failed" -eq 0 ] && echo "check_faults: every case holds" || echo "check_faults: some cases fail" >&2
exit "$failed"
