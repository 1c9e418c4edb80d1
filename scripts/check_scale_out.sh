#!/bin/sh
# Checks that a grid run through job lists gives what a local run gives: the
# same run records (every field but the timings) and byte-identical summaries,
# through GNU parallel and, where `sbatch` is available, through Slurm.
#
#   sh scripts/check_scale_out.sh [WORK_DIR]        (default /tmp/stablebc_scale_out)
#
# On a cluster's login node, run it from a shared file system with the
# project built (sh scripts/build.sh). Without Slurm it checks GNU parallel
# only and says so. STABLEBC=path overrides the binary (default build/stablebc).
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
bin=${STABLEBC:-$here/build/stablebc}
work=${1:-/tmp/stablebc_scale_out}
[ -x "$bin" ] || { echo "check_scale_out: $bin not found; build first (sh scripts/build.sh)" >&2; exit 1; }
if ! command -v parallel >/dev/null; then
  if [ "$(id -u)" -eq 0 ]; then
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends parallel >/dev/null
  else
    echo "check_scale_out: GNU parallel is missing (apt-get install parallel)" >&2; exit 1
  fi
fi
rm -rf "$work"
mkdir -p "$work"
grid="reproduce --task intersection --demos 2,5 --reps 3 --algs bc,stable_bc --epochs 400 --rollouts 20"
start=$(date +%s)

echo "== local: $grid --jobs 2"
$bin $grid --jobs 2 --out "$work/local" > "$work/local.log"

echo "== GNU parallel"
$bin $grid --out "$work/parallel" --emit-jobs "$work/parallel_jobs" > "$work/parallel_emit.log"
parallel -j 2 < "$work/parallel_jobs/data.txt" > "$work/parallel_run.log" 2>&1
parallel -j 2 < "$work/parallel_jobs/jobs.txt" >> "$work/parallel_run.log" 2>&1
$bin reproduce --config "$work/parallel/experiment.json" --out "$work/parallel" > "$work/parallel_gather.log"
cmake -DA="$work/local" -DB="$work/parallel" -P "$here/scripts/compare_results.cmake"

if command -v sbatch >/dev/null && sinfo -h >/dev/null 2>&1; then
  echo "== Slurm ($(sinfo -h -o '%P %D node(s) %c cpus' | head -1))"
  $bin $grid --out "$work/slurm" --emit-jobs "$work/slurm_jobs" > "$work/slurm_emit.log"
  sh "$work/slurm_jobs/submit.sh"
  # Wait for both arrays to leave the queue.
  while squeue -h -n stablebc-data,stablebc-jobs 2>/dev/null | grep -q .; do sleep 2; done
  if grep -l -i "error" "$work"/slurm_jobs/logs/*.out 2>/dev/null; then
    echo "check_scale_out: a Slurm task failed; see the logs above" >&2; exit 1
  fi
  $bin reproduce --config "$work/slurm/experiment.json" --out "$work/slurm" > "$work/slurm_gather.log"
  cmake -DA="$work/local" -DB="$work/slurm" -P "$here/scripts/compare_results.cmake"
  slurm=checked
else
  echo "== Slurm: no sbatch/sinfo here; skipped (on this machine: sh ../shared/tools/slurm-local.sh start)"
  slurm=skipped
fi
echo "check_scale_out: local = GNU parallel${slurm:+, Slurm $slurm} ($(( $(date +%s) - start )) s, in $work)"
