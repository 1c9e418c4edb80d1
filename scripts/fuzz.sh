#!/bin/sh
# Builds the libFuzzer harnesses of the loaders with clang (ASan + UBSan) into
# build-fuzz/ and runs each for SECONDS (default 600) on a copy of its seed
# corpus (tests/fuzz/corpus/<target>). Crashing inputs land in
# build-fuzz/artifacts/<target>/; copy them to tests/fuzz/regressions/<target>/
# so that the normal test suite replays them (test_fuzz_regressions.cpp).
#   sh scripts/fuzz.sh [SECONDS] [TARGET ...]
#   targets: csv_loader rows_json_importer policy_loader checkpoint_loader hdf5_loader
# An input that takes over 25 s is a finding (a hang). FUZZ_FLAGS passes more
# libFuzzer flags, e.g. FUZZ_FLAGS="-fork=1 -ignore_timeouts=1" to go on past
# libhdf5's known loops (docs/robot-data.md).
# STABLEBC_FUZZ_NO_BUILD=1 skips the build (a second instance running other
# targets on the other core).
set -eu
cd "$(dirname "$0")/.."
seconds=${1:-600}
[ $# -gt 0 ] && shift
targets=${*:-"csv_loader rows_json_importer policy_loader checkpoint_loader hdf5_loader"}
if [ -z "${STABLEBC_FUZZ_NO_BUILD:-}" ]; then
  CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=Release -DSTABLEBC_FUZZ=ON
  for t in $targets; do cmake --build build-fuzz -j 2 --target "fuzz_$t"; done
fi
for t in $targets; do
  mkdir -p "build-fuzz/corpus/$t" "build-fuzz/artifacts/$t"
  cp -n tests/fuzz/corpus/"$t"/* "build-fuzz/corpus/$t/" 2>/dev/null || true
  echo "fuzz.sh: $t for ${seconds}s"
  ASAN_OPTIONS="detect_leaks=0:detect_odr_violation=0" UBSAN_OPTIONS="halt_on_error=1" \
    "build-fuzz/tests/fuzz/fuzz_$t" -max_total_time="$seconds" -print_final_stats=1 -rss_limit_mb=4096 -timeout=25 ${FUZZ_FLAGS:-} \
    -artifact_prefix="build-fuzz/artifacts/$t/" "build-fuzz/corpus/$t" \
    > "build-fuzz/$t.log" 2>&1 || echo "fuzz.sh: $t stopped with a finding (see build-fuzz/$t.log)"
  grep -E '^(#[0-9]+.*DONE|stat::number_of_executed_units|stat::average_exec_per_sec|stat::new_units_added)' \
    "build-fuzz/$t.log" || true
  grep -o 'cov: [0-9]*' "build-fuzz/$t.log" | tail -1 || true
done
