#!/bin/sh
# Builds the reproduction image (docker/Dockerfile) for real and checks it:
# the image's build step runs the whole test suite; then the quick profile's
# smallest task (air hockey, 15 and 60 s, 3 players, BC and Stable-BC) runs
# inside the image and outside it, and the two must give the same run records
# (every field but the timings) and a byte-identical summary.csv.
#
#   sh scripts/check_docker.sh [WORK_DIR]        (default /tmp/stablebc_docker_check)
#
# The image is built from the committed tree (git archive HEAD, its commit
# noted in .source_commit so the records inside name it), so commit first.
# With a running Docker engine it uses docker; otherwise OCI_BUILD (default
# ../shared/tools/oci-build.sh beside the project: buildah, no engine, needs
# root). STABLEBC=path overrides the binary outside (default build/stablebc,
# which must be built from the same commit). WORK_DIR is emptied first, so it
# must be missing, empty or made by this script.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
bin=${STABLEBC:-$here/build/stablebc}
work=${1:-/tmp/stablebc_docker_check}
[ -x "$bin" ] || { echo "check_docker: $bin not found; build first (sh scripts/build.sh)" >&2; exit 1; }
if ! git -C "$here" diff --quiet HEAD --; then
  echo "check_docker: uncommitted changes in $here; commit first (the image is built from HEAD)" >&2
  exit 1
fi
commit=$(git -C "$here" rev-parse --short=12 HEAD)
# The records name the commit their binary was built from: both sides must be HEAD.
if ! grep -q -a "$commit" "$bin"; then
  echo "check_docker: $bin was not built from HEAD ($commit); rebuild first (sh scripts/build.sh)" >&2
  exit 1
fi
if [ -d "$work" ] && [ -n "$(ls -A "$work")" ] && [ ! -f "$work/.check_docker" ]; then
  echo "check_docker: $work is not empty and was not made by this script; give another WORK_DIR" >&2
  exit 1
fi
grid="reproduce --task air_hockey --demos 15,60 --reps 3 --algs bc,stable_bc --jobs 2"
rm -rf "$work"
mkdir -p "$work/context" "$work/results"
touch "$work/.check_docker"
git -C "$here" archive -o "$work/source.tar" HEAD
tar -x -f "$work/source.tar" -C "$work/context"
echo "$commit" > "$work/context/.source_commit"
# OpenBLAS picks its kernels by CPU unless OPENBLAS_CORETYPE says otherwise,
# and other kernels sum in another order: the run inside gets the settings
# the run outside has, or the two differ in the last bits (found so here,
# where the machine sets OPENBLAS_CORETYPE=Haswell on an AVX-512 CPU).
blas_env=$(env | grep -E '^(OPENBLAS_CORETYPE|OPENBLAS_L2_SIZE|OPENBLAS_NUM_THREADS|OMP_NUM_THREADS)=' | tr '\n' ' ')
inside="env $blas_env./build/stablebc $grid --out results/inside"

start=$(date +%s)
echo "== the image: build (setup, compile, tests), then inside: $inside"
cd "$work/context"
if command -v docker >/dev/null && docker info >/dev/null 2>&1; then
  docker build -f docker/Dockerfile -t stablebc . > "$work/image.log" 2>&1 \
    || { tail -30 "$work/image.log" >&2; echo "check_docker: the image failed to build, see $work/image.log" >&2; exit 1; }
  docker run --rm --user "$(id -u):$(id -g)" -v "$work/results:/stablebc/results" stablebc sh -c "$inside" \
    >> "$work/image.log" 2>&1 \
    || { tail -30 "$work/image.log" >&2; echo "check_docker: the run inside the image failed, see $work/image.log" >&2; exit 1; }
else
  oci=${OCI_BUILD:-$here/../shared/tools/oci-build.sh}
  [ -f "$oci" ] || { echo "check_docker: neither docker nor $oci (set OCI_BUILD)" >&2; exit 1; }
  sh "$oci" -f docker/Dockerfile -t stablebc --run "$inside" --volume "$work/results:/stablebc/results" . \
    > "$work/image.log" 2>&1 \
    || { tail -30 "$work/image.log" >&2; echo "check_docker: building or running the image failed, see $work/image.log" >&2; exit 1; }
fi
cd "$here"
image_done=$(date +%s)
grep -E "tests passed|tests failed" "$work/image.log" || true

echo "== outside: $bin $grid"
"$bin" $grid --out "$work/outside" > "$work/outside.log"
cmake -DA="$work/results/inside" -DB="$work/outside" -P "$here/scripts/compare_results.cmake"
end=$(date +%s)
echo "check_docker: passed; image built, tested and run in $((image_done - start)) s, the run outside took $((end - image_done)) s"
