#!/bin/sh
# What a lone job's second core buys the Stable-BC step (issue 30): for each
# shape, in one run, stablebc_bench's scale_step_threads on 1 and on 2
# threads (the products threaded by OpenBLAS; LAPACK's eigvals and the
# screen on one) and scripts/bench_scale.py's
# reference-style and functorch steps on 2 threads, each in a process of its
# own, ROUNDS times in alternation (default 2, the fastest kept). Writes
# OUT/threads.json and OUT/threads.md atomically after every shape.
#
#   sh scripts/bench_threads.sh [OUT]        # default results/scale; after sh scripts/build.sh
#   NX="14 64" BATCH=256 FORMS=stable_bc sh scripts/bench_threads.sh /tmp/t
set -eu
. "$(dirname "$0")/bench_common.sh"
out=${1:-results/scale}
bench=build/stablebc_bench
need_built "$bench"
mkdir -p "$out"
make_work
rounds=${ROUNDS:-2}
: >"$work/rows.jsonl"
for form in ${FORMS:-stable_bc stable_bc_mb}; do
  case $form in stable_bc) f=1 ;; stable_bc_mb) f=2 ;; *) echo "bench_threads.sh: unknown form $form" >&2; exit 2 ;; esac
  for batch in ${BATCH:-256 1024}; do
    for nx in ${NX:-14 32 64}; do
      echo "== $form nx $nx batch $batch" >&2
      for r in $(seq "$rounds"); do
        for threads in 1 2; do
          name="scale_step_threads/nx:$nx/batch:$batch/form:$f/threads:$threads/real_time"
          "$bench" --benchmark_filter="^$name\$" --benchmark_format=json --benchmark_min_time=1 >"$work/cpp.json" 2>/dev/null
          /usr/bin/python3 - "$work/cpp.json" "$form" "$nx" "$batch" "$threads" "$r" <<'PY' >>"$work/rows.jsonl"
import json, sys
b = json.load(open(sys.argv[1]))["benchmarks"][0]
ms = b["real_time"] if b["time_unit"] == "ms" else b["real_time"] / 1e6
print(json.dumps({"impl": "project", "form": sys.argv[2], "nx": int(sys.argv[3]), "batch": int(sys.argv[4]),
                  "threads": int(sys.argv[5]), "round": int(sys.argv[6]), "ms_per_step": ms,
                  "eigvals_samples": b.get("eigvals_samples")}))
PY
        done
        for route in reference functorch; do
          /usr/bin/python3 scripts/bench_scale.py --route "$route" --form "$form" --nx "$nx" --batch "$batch" \
            --threads 2 --reps 2 >"$work/py.json"
          /usr/bin/python3 - "$work/py.json" "$r" <<'PY' >>"$work/rows.jsonl"
import json, sys
p = json.load(open(sys.argv[1]))
print(json.dumps({"impl": p["route"], "form": p["form"], "nx": p["nx"], "batch": p["batch"], "threads": 2,
                  "round": int(sys.argv[2]), "ms_per_step": p["ms_per_step"]}))
PY
        done
      done
      /usr/bin/python3 - "$work/rows.jsonl" "$out" "$blas" <<'PY'
import json, os, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
best = {}
for r in rows:
    key = (r["form"], r["batch"], r["nx"], r["impl"], r["threads"])
    if key not in best or r["ms_per_step"] < best[key]["ms_per_step"]:
        best[key] = r
shapes = sorted({k[:3] for k in best})
table = []
for form, batch, nx in shapes:
    g = lambda impl, t: best.get((form, batch, nx, impl, t), {}).get("ms_per_step")
    one, two, ref, fun = g("project", 1), g("project", 2), g("reference", 2), g("functorch", 2)
    faster_py = min(v for v in (ref, fun) if v is not None) if (ref or fun) else None
    table.append({"form": form, "batch": batch, "nx": nx, "project_1_thread_ms": one, "project_2_threads_ms": two,
                  "speedup": one / two if one and two else None, "reference_2_threads_ms": ref,
                  "functorch_2_threads_ms": fun,
                  "project_over_faster_python": two / faster_py if two and faster_py else None,
                  "eigvals_samples": best.get((form, batch, nx, "project", 2), {}).get("eigvals_samples")})
out, blas = sys.argv[2], sys.argv[3]
doc = {"what": "Stable-BC step on 1 and 2 threads (scripts/bench_threads.sh), fastest of the rounds",
       "blas": blas, "rows": table}
tmp = os.path.join(out, "threads.json.tmp")
json.dump(doc, open(tmp, "w"), indent=1)
os.replace(tmp, os.path.join(out, "threads.json"))
f = lambda v, p=1: "-" if v is None else f"{v:.{p}f}"
lines = ["# The Stable-BC step on two threads", "",
         f"`sh scripts/bench_threads.sh`, policy 2 x 256 ReLU, ny 3; BLAS `{blas}`.", "",
         "| form | batch | nx | project, 1 thread (ms) | project, 2 threads (ms) | speed-up | reference, 2 threads (ms) "
         "| functorch, 2 threads (ms) | project / faster Python | samples to eigvals |",
         "|---|---|---|---|---|---|---|---|---|---|"]
for t in table:
    lines.append(f"| {t['form']} | {t['batch']} | {t['nx']} | {f(t['project_1_thread_ms'])} | "
                 f"{f(t['project_2_threads_ms'])} | {f(t['speedup'], 2)}x | {f(t['reference_2_threads_ms'])} | "
                 f"{f(t['functorch_2_threads_ms'])} | {f(t['project_over_faster_python'], 2)}x | "
                 f"{f(t['eigvals_samples'], 0)} |")
tmp = os.path.join(out, "threads.md.tmp")
open(tmp, "w").write("\n".join(lines) + "\n")
os.replace(tmp, os.path.join(out, "threads.md"))
PY
    done
  done
done
echo "bench_threads.sh: wrote $out/threads.json and $out/threads.md" >&2
