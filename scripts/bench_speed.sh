#!/bin/sh
# The speed table of README.md's "Speed" section, measured in one run: the
# project's benchmark (build/stablebc_bench) and the reference-style Python
# step (scripts/bench_reference.py, Debian's python3-torch: the same LibTorch
# and BLAS) taken in alternation, ROUNDS times (default 3), keeping the fastest
# time of each row: on a shared machine the slowest rounds measure the
# neighbours, not the code. Prints markdown.
#
#   sh scripts/bench_speed.sh          # after sh scripts/build.sh
#   ROUNDS=5 sh scripts/bench_speed.sh
set -eu
. "$(dirname "$0")/bench_common.sh"
bench=build/stablebc_bench
need_built "$bench"
python=/usr/bin/python3
"$python" -c 'import torch' 2>/dev/null ||
  { echo "bench_speed.sh: the reference needs Debian's python3-torch (apt-get install python3-torch)" >&2; exit 1; }
rounds=${ROUNDS:-3}
make_work
out=$work
i=1
while [ "$i" -le "$rounds" ]; do
  echo "round $i/$rounds ..." >&2
  # (no pipefail in sh: each tool's output goes to a file and its status is checked)
  "$bench" --benchmark_filter='^(train_step/(bc|stable_bc)|quadrotor_train_step)/' --benchmark_repetitions=3 \
    --benchmark_report_aggregates_only=true >"$out/bench.txt" 2>"$out/bench.err" ||
    { echo "bench_speed.sh: $bench failed:" >&2; cat "$out/bench.err" >&2; exit 1; }
  "$python" scripts/bench_reference.py >"$out/reference.txt" ||
    { echo "bench_speed.sh: scripts/bench_reference.py failed" >&2; exit 1; }
  awk '/_median/ { name = $1; sub(/_median$/, "", name); t = $2
                   if ($3 == "us") t /= 1000; else if ($3 == "ns") t /= 1e6; else if ($3 == "s") t *= 1000
                   print name, t }' "$out/bench.txt" >>"$out/ours"
  awk 'NF >= 2 { print $1, $2 }' "$out/reference.txt" >>"$out/reference"
  [ -s "$out/ours" ] && [ -s "$out/reference" ] ||
    { echo "bench_speed.sh: a benchmark printed no times (see $bench --benchmark_list_tests)" >&2; exit 1; }
  i=$((i + 1))
done
awk '
  FILENAME == ARGV[1] { if (!($1 in ref) || $2 < ref[$1]) ref[$1] = $2; next }
  { if (!($1 in ours) || $2 < ours[$1]) ours[$1] = $2 }
  END {
    print "| step | reference (Python) | project | project / reference |"
    print "|---|---|---|---|"
    split("bc/10 bc/200 bc/1000 stable_bc/10 stable_bc/200 stable_bc/1000", rows, " ")
    for (i = 1; i <= 6; ++i) {
      r = "reference_step/" rows[i]; o = "train_step/" rows[i]
      printf "| %s | %.3f ms | %.3f ms | %.2fx |\n", rows[i], ref[r], ours[o], ours[o] / ref[r]
    }
    q = ours["quadrotor_train_step/stable_bc/480"]; b = ours["quadrotor_train_step/bc/480"]
    printf "\n| quadrotor step, batch 480 | BC | model-based Stable-BC | Stable-BC / BC |\n|---|---|---|---|\n"
    printf "| project | %.3f ms | %.3f ms | %.2fx |\n", b, q, q / b
  }' "$out/reference" "$out/ours"
