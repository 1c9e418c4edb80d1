#!/bin/sh
# The main job: set up, build, and run a quick intersection reproduction
# (BC against Stable-BC, 5 and 20 demonstrations, 3 repetitions, about 2
# minutes on 2 cores). Results, tables and figures go to results/intersection_quick;
# a rerun resumes and repeats nothing. Extra arguments go to `stablebc reproduce`.
set -eu
cd "$(dirname "$0")/.."
if [ "$(id -u)" -eq 0 ]; then sh scripts/setup.sh; else sudo sh scripts/setup.sh; fi
sh scripts/build.sh
./build/stablebc reproduce --task intersection --demos 5,20 --reps 3 --algs bc,stable_bc \
  --out results/intersection_quick "$@"
