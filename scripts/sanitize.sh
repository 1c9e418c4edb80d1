#!/bin/sh
# Builds the project with AddressSanitizer and UndefinedBehaviorSanitizer into
# build-asan/ and runs the whole test suite there. LibTorch is not
# instrumented; scripts/sanitizer.supp suppresses only leaks reported inside it.
# About 15 minutes of build and 5 of tests on 2 cores; run it before a change
# lands on main (it is too slow for CI's time budget next to the normal build).
#   sh scripts/sanitize.sh [extra ctest arguments, e.g. -R Trainer]
set -eu
cd "$(dirname "$0")/.."
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Release -DSTABLEBC_SANITIZE=address,undefined
cmake --build build-asan -j 2
supp="$(pwd)/scripts/sanitizer.supp"
# detect_odr_violation=0: LibTorch's shared libraries and our static archive both
# carry some header-only globals (c10 type names); that is not our ODR problem.
ASAN_OPTIONS="detect_leaks=1:detect_odr_violation=0:abort_on_error=0:strict_string_checks=1" \
LSAN_OPTIONS="suppressions=$supp:print_suppressions=0" \
UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
  ctest --test-dir build-asan --output-on-failure -j 2 "$@"
