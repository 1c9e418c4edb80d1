#!/bin/sh
# A trained intersection policy in a robot's control loop, in one run:
#   1. batch-1 latency of TorchScript, the runtime (float, double) and ONNX
#      Runtime (through node: an upper bound, its binding included);
#   2. the 1 kHz loop of examples/deploy_policy (the runtime, the policy
#      inferred at every tick), TICKS ticks, pinned to core 1: alone and with
#      stress-ng loading core 0 (and, for the "stress-both" row, both cores),
#      as SCHED_OTHER, as SCHED_FIFO 80 with mlockall, and the latter
#      sleeping only until 100 us before each deadline and spinning from there;
#      with RT_UNTHROTTLE=1 (root) also "fifo-busy": never sleeping (spinning
#      990 us of each 1 ms), which needs the kernel's real-time throttling
#      (sched_rt_runtime_us, 95 % by default) off for the run; it is restored.
# LOOPS="stress:fifo alone:other" picks rows (default: all).
# Writes OUT/latency.json, OUT/loop_<load>_<sched>.json and OUT/deadlines.md
# (each atomically; a run killed halfway keeps the finished files).
#
#   sh scripts/bench_deadlines.sh [OUT]     # default results/deploy; after sh scripts/build.sh
#   TICKS=10000 sh scripts/bench_deadlines.sh /tmp/quick
set -eu
. "$(dirname "$0")/bench_common.sh"
out=${1:-results/deploy}
ticks=${TICKS:-100000}
build=build
need_built "$build/stablebc" "$build/stablebc_bench"
command -v stress-ng >/dev/null || { echo "bench_deadlines.sh: stress-ng missing (sh scripts/setup.sh)" >&2; exit 1; }
mkdir -p "$out"
work=$(mktemp -d)
trap 'rm -rf "$work"; [ -n "${stress_pid:-}" ] && kill "$stress_pid" 2>/dev/null; [ -n "${throttle:-}" ] && echo "$throttle" >/proc/sys/kernel/sched_rt_runtime_us; true' EXIT

echo "== a trained intersection policy (10 demonstrations, Stable-BC)" >&2
"$build/stablebc" collect --task intersection --demos 10 --seed 1 --out "$work/demos.csv" >/dev/null
"$build/stablebc" train --task intersection --data "$work/demos.csv" --alg stable_bc --seed 1 --log-every 0 \
  --export onnx,runtime --out "$work/run" | tail -3 >&2

echo "== the deploy example, built against the installed package" >&2
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cmake -S examples/deploy_policy -B "$work/example" -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/example" >/dev/null
deploy="$work/example/deploy_policy"

echo "== batch-1 latency" >&2
"$build/stablebc_bench" --benchmark_filter='policy_call/' --benchmark_repetitions=1 \
  --benchmark_format=json >"$work/bench.json"
node scripts/onnx/latency.js "$work/run/policy.onnx" 4 100000 >"$work/onnx.json"
/usr/bin/python3 - "$work/bench.json" "$work/onnx.json" "$out/latency.json" <<'PY'
import json, os, sys
bench, onnx, out = sys.argv[1:]
b = json.load(open(bench))
rows = {}
for r in b["benchmarks"]:
    rows[r["name"]] = {k: r[k] for k in ("p50_us", "p99_us", "p999_us", "max_us") if k in r}
rows["onnxruntime_node/batch1"] = json.load(open(onnx))
doc = {"context": {k: b["context"].get(k) for k in ("date", "host_name", "num_cpus", "mhz_per_cpu")},
       "note": "one run; TorchScript and the runtime time an intersection-sized policy (4-64-64-2 ReLU) in "
               "stablebc_bench; ONNX Runtime the trained intersection policy through onnxruntime-node "
               "(its N-API binding and promise included)",
       "latency_us": rows}
tmp = out + ".tmp"
json.dump(doc, open(tmp, "w"), indent=1)
os.replace(tmp, out)
PY

loop() {  # load mode
  case "$2" in
    other) flags="" ;;
    fifo) flags="--fifo --mlock" ;;
    fifo-spin) flags="--fifo --mlock --spin-us 100" ;;
    fifo-busy) flags="--fifo --mlock --spin-us 990" ;;
  esac
  throttle=""
  if [ "$2" = fifo-busy ]; then
    throttle=$(cat /proc/sys/kernel/sched_rt_runtime_us)
    echo -1 >/proc/sys/kernel/sched_rt_runtime_us
  fi
  stress_pid=""
  case "$1" in
    stress) stress-ng --cpu 1 --taskset 0 --timeout 0 --quiet & stress_pid=$! ;;
    stress-both) stress-ng --cpu 2 --taskset 0,1 --timeout 0 --quiet & stress_pid=$! ;;
  esac
  [ -n "$stress_pid" ] && sleep 2
  echo "== loop: $ticks ticks, $1, $2" >&2
  # shellcheck disable=SC2086
  "$deploy" "$work/run/policy.sbcw" --ticks "$ticks" --rate-hz 1000 --policy-hz 1000 --cpu 1 $flags \
    --json "$out/loop_$1_$2.json" | sed 's/^/   /' >&2
  [ -n "$throttle" ] && echo "$throttle" >/proc/sys/kernel/sched_rt_runtime_us
  if [ -n "$stress_pid" ]; then kill "$stress_pid"; wait "$stress_pid" 2>/dev/null || true; stress_pid=""; fi
}
rows="alone:other alone:fifo alone:fifo-spin stress:other stress:fifo stress:fifo-spin stress-both:fifo-spin"
[ "${RT_UNTHROTTLE:-0}" = 1 ] && rows="$rows alone:fifo-busy stress:fifo-busy"
for row in ${LOOPS:-$rows}; do loop "${row%%:*}" "${row#*:}"; done

/usr/bin/python3 - "$out" "$ticks" <<'PY'
import json, os, sys
out, ticks = sys.argv[1], int(sys.argv[2])
lat = json.load(open(f"{out}/latency.json"))["latency_us"]
lines = ["# Policies in a 1 kHz control loop", "",
         "Written by `scripts/bench_deadlines.sh` (one run). Batch-1 latency, one thread:", "",
         "| policy call | p50 us | p99 us | p99.9 us | max us |", "|---|---|---|---|---|"]
for name, r in lat.items():
    lines.append(f"| {name} | {r['p50_us']:.2f} | {r['p99_us']:.2f} | {r['p999_us']:.2f} | {r['max_us']:.1f} |")
lines += ["", f"The loop: examples/deploy_policy, {ticks:,} ticks at 1 kHz on absolute `clock_nanosleep` deadlines, "
          "the trained intersection policy (runtime, double) inferred at every tick, pinned to core 1; "
          "stress-ng on core 0 (stress) or on both cores (stress-both).", "",
          "| load | scheduling | inference p99 us | inference max us | lateness p99 us | lateness p99.9 us | worst lateness us | late ticks | missed deadlines |",
          "|---|---|---|---|---|---|---|---|---|"]
names = {"other": "SCHED_OTHER", "fifo": "SCHED_FIFO 80 + mlockall",
         "fifo-spin": "SCHED_FIFO 80 + mlockall, spin the last 100 us",
         "fifo-busy": "SCHED_FIFO 80 + mlockall, spin 990 us, RT throttling off"}
for load in ("alone", "stress", "stress-both"):
    for sched in ("other", "fifo", "fifo-spin", "fifo-busy"):
        p = f"{out}/loop_{load}_{sched}.json"
        if not os.path.exists(p):
            continue
        r = json.load(open(p))
        s = names[sched]
        i, l = r["inference_us"], r["lateness_us"]
        # Records before late_ticks existed counted late ticks as missed_deadlines.
        late = r.get("late_ticks", r["missed_deadlines"])
        missed = r["missed_deadlines"] if "late_ticks" in r else "not counted"
        lines.append(f"| {load} | {s} | {i['p99']:.2f} | {i['max']:.1f} | {l['p99']:.1f} | {l['p999']:.1f} | {l['max']:.1f} | {late} | {missed} |")
tmp = f"{out}/deadlines.md.tmp"
open(tmp, "w").write("\n".join(lines) + "\n")
os.replace(tmp, f"{out}/deadlines.md")
print("\n".join(lines))
PY
