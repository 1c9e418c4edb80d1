#!/bin/sh
# The main job: set up, build, and run the default experiment (no arguments needed).
set -eu
cd "$(dirname "$0")/.."
if [ "$(id -u)" -eq 0 ]; then sh scripts/setup.sh; else sudo sh scripts/setup.sh; fi
sh scripts/build.sh
./build/stablebc demo "$@"
