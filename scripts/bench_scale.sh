#!/bin/sh
# The Stable-BC step at robot sizes (issue 30), the project's against the
# Python a user would write, in one run: for each shape, in alternation
# ROUNDS times (default 2, the fastest kept), stablebc_bench's scale_step in a
# process of its own, the step's floor (its products, and eigvals on as many
# samples as the project's step sent there: bench_scale.py --route floor),
# scripts/bench_scale.py's reference-style step and its functorch
# vmap(jacrev) step; each with its peak resident memory
# (/usr/bin/time). One thread each. Writes OUT/scale.json and OUT/scale.md
# (atomically, after every shape: a killed run keeps what it measured).
#
#   sh scripts/bench_scale.sh [OUT]          # default results/scale; after sh scripts/build.sh
#   NX="7 14" FORMS=stable_bc BATCH="256 1024" TANH="0 1" NY="3 6" sh scripts/bench_scale.sh /tmp/s
set -eu
. "$(dirname "$0")/bench_common.sh"
out=${1:-results/scale}
bench=build/stablebc_bench
need_built "$bench"
[ -x /usr/bin/time ] || { echo "bench_scale.sh: /usr/bin/time missing (apt-get install time)" >&2; exit 1; }
mkdir -p "$out"
make_work
rounds=${ROUNDS:-2}
: >"$work/rows.jsonl"
for form in ${FORMS:-stable_bc stable_bc_mb}; do
  case $form in stable_bc) f=1 ;; stable_bc_mb) f=2 ;; *) echo "bench_scale.sh: unknown form $form" >&2; exit 2 ;; esac
  for tanh in ${TANH:-0}; do
    for batch in ${BATCH:-256}; do
      for ny in ${NY:-3}; do
        for nx in ${NX:-2 7 14 32 64}; do
          [ "$f" = 2 ] && [ $((nx % 2)) = 1 ] && continue
          name="scale_step/nx:$nx/ny:$ny/batch:$batch/tanh:$tanh/form:$f"
          pyflags="--nx $nx --ny $ny --batch $batch --form $form"
          [ "$tanh" = 1 ] && pyflags="$pyflags --tanh"
          echo "== $form nx $nx ny $ny batch $batch tanh $tanh" >&2
          for r in $(seq "$rounds"); do
            /usr/bin/time -f '%M' -o "$work/mem" "$bench" --benchmark_filter="^$name\$" --benchmark_format=json \
              --benchmark_min_time=1 >"$work/cpp.json" 2>/dev/null
            /usr/bin/python3 - "$work/cpp.json" "$work/mem" "$r" <<'PY' >>"$work/rows.jsonl"
import json, sys
b = json.load(open(sys.argv[1]))["benchmarks"][0]
ms = b["real_time"] if b["time_unit"] == "ms" else b["real_time"] / 1e6
print(json.dumps({"impl": "project", "name": b["name"], "round": int(sys.argv[3]), "ms_per_step": ms,
                  "eigvals_samples": b.get("eigvals_samples"), "certified_samples": b.get("certified_samples"),
                  "peak_rss_mb": int(open(sys.argv[2]).read().split()[-1]) / 1024}))
PY
            # the floor: the step's products and eigvals on as many samples as the project's step sent there
            eig=$(/usr/bin/python3 -c 'import json,sys; print(round(json.loads(open(sys.argv[1]).read().splitlines()[-1])["eigvals_samples"] or 0))' "$work/rows.jsonl")
            # shellcheck disable=SC2086
            /usr/bin/python3 scripts/bench_scale.py --route floor --eigvals "$eig" $pyflags --reps 2 >"$work/floor.json"
            /usr/bin/python3 - "$work/floor.json" "$name" "$r" <<'PY' >>"$work/rows.jsonl"
import json, sys
p = json.load(open(sys.argv[1]))
p["impl"] = "floor"
p["name"] = sys.argv[2]
p["round"] = int(sys.argv[3])
print(json.dumps(p))
PY
            for route in reference functorch; do
              # shellcheck disable=SC2086
              /usr/bin/time -f '%M' -o "$work/mem" /usr/bin/python3 scripts/bench_scale.py --route $route $pyflags \
                --reps 2 >"$work/py.json"
              /usr/bin/python3 - "$work/py.json" "$work/mem" "$name" "$r" <<'PY' >>"$work/rows.jsonl"
import json, sys
p = json.load(open(sys.argv[1]))
p["peak_rss_mb"] = int(open(sys.argv[2]).read().split()[-1]) / 1024
p["impl"] = "python_" + p["route"]
p["name"] = sys.argv[3]
p["round"] = int(sys.argv[4])
print(json.dumps(p))
PY
            done
          done
          /usr/bin/python3 - "$work/rows.jsonl" "$out" "$blas" <<'PY'
import json, os, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
out, blas = sys.argv[2], sys.argv[3]
best = {}
for r in rows:
    k = (r["name"], r["impl"])
    if k not in best or r["ms_per_step"] < best[k]["ms_per_step"]:
        best[k] = r
names = sorted({r["name"] for r in rows}, key=lambda n: [int(p.split(":")[1]) for p in n.split("/")[1:]][::-1])
doc = {"blas": blas, "threads": 1, "note": "fastest of the rounds; peak RSS of that process", "rows": rows,
       "best": [best[k] for k in sorted(best)]}
tmp = f"{out}/scale.json.tmp"
json.dump(doc, open(tmp, "w"), indent=1)
os.replace(tmp, f"{out}/scale.json")
lines = ["| form | nx | ny | batch | act | project ms | eigvals / step | floor ms (products + eigvals) | project / floor | "
         "Python reference ms | functorch ms | project / faster Python | peak MB (project, ref, functorch) |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
for n in names:
    f = dict(p.split(":") for p in n.split("/")[1:])
    pr, ref, fx = best.get((n, "project")), best.get((n, "python_reference")), best.get((n, "python_functorch"))
    fl = best.get((n, "floor"))
    if not (pr and ref and fx):
        continue
    floor = (f"{fl['ms_per_step']:.1f} ({fl['products_ms']:.1f} + {fl['eigvals_ms']:.1f}) | "
             f"{pr['ms_per_step'] / fl['ms_per_step']:.2f}x") if fl else "- | -"
    faster = min(ref["ms_per_step"], fx["ms_per_step"])
    form = {"1": "model-free", "2": "model-based"}[f["form"]]
    lines.append(f"| {form} | {f['nx']} | {f['ny']} | {f['batch']} | {'tanh' if f['tanh'] == '1' else 'ReLU'} | "
                 f"{pr['ms_per_step']:.1f} | {pr['eigvals_samples']:.0f} | {floor} | {ref['ms_per_step']:.1f} | {fx['ms_per_step']:.1f} | "
                 f"{pr['ms_per_step'] / faster:.2f}x | {pr['peak_rss_mb']:.0f}, {ref['peak_rss_mb']:.0f}, {fx['peak_rss_mb']:.0f} |")
tmp = f"{out}/scale.md.tmp"
open(tmp, "w").write(f"Written by scripts/bench_scale.sh; one thread, BLAS {blas}.\n\n" + "\n".join(lines) + "\n")
os.replace(tmp, f"{out}/scale.md")
PY
        done
      done
    done
  done
done
cat "$out/scale.md"
