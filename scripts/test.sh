#!/bin/sh
# Sets up the machine (scripts/setup.sh), builds, and runs the unit tests with ctest.
set -eu
cd "$(dirname "$0")/.."
if [ "$(id -u)" -eq 0 ]; then sh scripts/setup.sh; else sudo sh scripts/setup.sh; fi
sh scripts/build.sh
ctest --test-dir build --output-on-failure -j 2
