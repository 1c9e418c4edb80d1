#!/bin/sh
# The sampled grid of README.md's "Speed" section: one run of every task,
# algorithm and data size of the quick profile (small and medium counts, rep 0:
# 22 runs), trained by two builds of stablebc in alternation (old first, then
# new first, and so on), one run at a time, each build in its own results
# folders (a task's runs share their data, as in a grid). Prints the summed training time per task of
# each build (one job, one thread, so wall time is CPU time) and whether the two
# builds' results agree (largest relative change of a final loss and of a
# test's mean score).
#
#   sh scripts/bench_grid_sample.sh OLD_STABLEBC NEW_STABLEBC [OUT_DIR]
#
# Takes about 20 minutes here. OUT_DIR (default: a temporary folder, removed
# afterwards) keeps both builds' records for a closer look.
set -eu
[ $# -ge 2 ] || { echo "usage: bench_grid_sample.sh OLD_STABLEBC NEW_STABLEBC [OUT_DIR]" >&2; exit 2; }
old=$(realpath "$1"); new=$(realpath "$2")
for b in "$old" "$new"; do [ -x "$b" ] || { echo "bench_grid_sample.sh: $b is not an executable" >&2; exit 2; }; done
if [ $# -ge 3 ]; then mkdir -p "$3"; out=$(cd "$3" && pwd); else out=$(mktemp -d); trap 'rm -rf "$out"' EXIT; fi

runs() {  # task, demos, algs, rollouts: one line per run
  for alg in $(echo "$3" | tr , ' '); do
    for d in $(echo "$2" | tr , ' '); do
      echo "$1 $alg/demos${d}_rep0 --demos $2 --reps 3 --algs $3 --seed 0 --epochs 0 --rollouts $4 --only $alg/demos${d}_rep0"
    done
  done
}
{
  runs intersection 5,20 bc,stable_bc,ccil,ccil_stable_bc 100
  runs quadrotor 5,10 bc,dart,stable_bc 100
  runs visual 100,500 bc,stable_bc 100
  runs air_hockey 15,60 bc,stable_bc 10
} >"$out/plan.txt"
total=$(wc -l <"$out/plan.txt")
i=0
while read -r task name args; do
  i=$((i + 1))
  order="old new"; [ $((i % 2)) -eq 0 ] && order="new old"
  for side in $order; do
    bin=$old; [ "$side" = new ] && bin=$new
    mkdir -p "$out/$side/$task"
    # shellcheck disable=SC2086
    (cd "$out/$side/$task" && "$bin" reproduce --task "$task" $args --out . </dev/null >>"$out/$side.log" 2>&1) ||
      { echo "bench_grid_sample.sh: $side failed on $task $name (log: $out/$side.log)" >&2; exit 1; }
  done
  echo "[$i/$total] $task $name" >&2
done <"$out/plan.txt"

/usr/bin/python3 - "$out" <<'EOF'
import glob, json, os, sys
out = sys.argv[1]
def load(side):
    recs = {}
    for f in glob.glob(f"{out}/{side}/*/runs/*/*.json"):
        r = json.load(open(f))
        recs[(r["task"], r["algorithm"], os.path.basename(f))] = r
    return recs
old, new = load("old"), load("new")
def drift(a, b):  # largest relative change of the final loss and of a test's mean score
    dl = abs(a["final_loss"] - b["final_loss"]) / max(abs(a["final_loss"]), 1e-12)
    dm = max((abs(a["tests"][t]["mean"] - b["tests"][t]["mean"]) / max(abs(a["tests"][t]["mean"]), 1e-12)
              for t in a["tests"]), default=0.0)
    return dl, dm
print("| task | runs | old: training s | new: training s | new / old | final loss, largest change | test mean, largest change |")
print("|---|---|---|---|---|---|---|")
tot = [0.0, 0.0]
runs = 0
for task in sorted({k[0] for k in old}):
    keys = sorted(k for k in old if k[0] == task and k in new)
    if not keys:
        continue
    to = sum(old[k]["timing_seconds"]["train"] for k in keys)
    tn = sum(new[k]["timing_seconds"]["train"] for k in keys)
    d = [drift(old[k], new[k]) for k in keys]
    tot[0] += to; tot[1] += tn; runs += len(keys)
    print(f"| {task} | {len(keys)} | {to:.1f} | {tn:.1f} | {tn / to:.2f}x | {max(x[0] for x in d):.1%} | {max(x[1] for x in d):.1%} |")
print(f"| all | {runs} | {tot[0]:.1f} | {tot[1]:.1f} | {tot[1] / tot[0]:.2f}x | | |")
EOF
