#!/bin/sh
# Installs every system package Stable-BC needs, from Debian's archive only.
# Idempotent: apt-get skips what is already installed. Used by README.md,
# .ci/run and docker/Dockerfile. Run as root (or through sudo).
set -eu

if [ "$(id -u)" -ne 0 ]; then
  echo "setup.sh: must run as root (try: sudo sh scripts/setup.sh)" >&2
  exit 1
fi

export DEBIAN_FRONTEND=noninteractive

# Why each package is here:
#   build-essential cmake ninja-build  toolchain (a fresh machine has none)
#   libtorch-dev                      the LibTorch C++ frontend (1.13.1, CPU)
#   libopenblas0-openmp               fast BLAS sharing LibTorch's OpenMP runtime;
#                                     the default reference BLAS is 3-6x slower and
#                                     the pthread build spins on 2 cores
#   libopencv-dev                     images (visual task, air-hockey camera)
#   libeigen3-dev                     small dense linear algebra outside torch
#   libfmt-dev                        formatting of progress lines and tables
#   libgtest-dev libgmock-dev         unit tests
#   libbenchmark-dev                  the stablebc_bench speed binary
#   libcli11-dev                      the stablebc command line (subcommands, --help)
#   nlohmann-json3-dev                configs, run records, JSON importer
#   gnuplot-nox                       PNG figures
#   python3-torch                     checks that exported TorchScript loads in Python
#   libboost-dev                      Boost.Math t and F distributions (paired tests, ANOVA)
#   libmujoco-dev                     the air-hockey table's physics (MuJoCo 2.2.2)
#   libqhull-dev                      named by MuJoCo's CMake config; without it configuring fails
#   libgl-dev libopengl-dev           MuJoCo's CMake config requires OpenGL even for headless physics
#   libegl-dev libegl-mesa0           MuJoCo's own renderer with no display (the arm's eval --video):
#   libgl1-mesa-dri                   an OpenGL context from EGL on Mesa's surfaceless platform,
#                                     drawn by Mesa's software driver (llvmpipe)
#   zlib1g-dev                        inflating the compressed entries of policy and checkpoint
#                                     archives to check their CRC-32 (LibTorch does not)
#   libcmark-gfm-dev                  the reports' HTML page: markdown rendered by GitHub's
#   libcmark-gfm-extensions-dev       CommonMark (cmark-gfm) with its table extension;
#                                     libcmark-dev, the reference cmark, has no tables
#   libhdf5-dev                       robomimic, D4RL and Minari demonstration files (HDF5, read
#                                     and written through its C API: datasets/sources)
#   python3-h5py                      the tests write their HDF5 fixtures with h5py, in each
#                                     layout exactly as those projects write theirs
#   libonnx-dev libprotobuf-dev       ONNX export (models/onnx): the ONNX protobuf classes, written
#                                     with protobuf, and onnx::checker on every export
#   stress-ng                         load on the other core while scripts/bench_deadlines.sh
#                                     measures the 1 kHz control loop's deadlines
#   nodejs npm                        (only if no node is installed) to run ONNX Runtime, the npm
#                                     package onnxruntime-node, in the ONNX parity tests
#   doxygen                           the API reference of the installed headers (docs/Doxyfile;
#                                     the api_docs test fails on any warning)
PACKAGES="build-essential cmake ninja-build libtorch-dev libopenblas0-openmp \
  libopencv-dev libeigen3-dev libfmt-dev libgtest-dev libgmock-dev \
  libbenchmark-dev libcli11-dev nlohmann-json3-dev gnuplot-nox python3-torch libboost-dev \
  libmujoco-dev libqhull-dev libgl-dev libopengl-dev libegl-dev libegl-mesa0 libgl1-mesa-dri zlib1g-dev libcmark-gfm-dev \
  libcmark-gfm-extensions-dev libhdf5-dev python3-h5py libonnx-dev libprotobuf-dev stress-ng doxygen"
command -v node >/dev/null 2>&1 && command -v npm >/dev/null 2>&1 || PACKAGES="$PACKAGES nodejs npm"

missing=""
for p in $PACKAGES; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed" || missing="$missing $p"
done

if [ -n "$missing" ]; then
  echo "setup.sh: installing:$missing"
  apt-get update
  # shellcheck disable=SC2086
  apt-get install -y --no-install-recommends $missing
  # The pthread OpenBLAS must never be the active BLAS here.
  if dpkg-query -W -f='${Status}' libopenblas0-pthread 2>/dev/null | grep -q "ok installed"; then
    apt-get remove -y libopenblas0-pthread || true
  fi
fi

# Point the BLAS/LAPACK alternatives at the OpenMP OpenBLAS.
arch_dir=/usr/lib/x86_64-linux-gnu
for lib in libblas.so.3 liblapack.so.3; do
  alt="${lib%.so.3}.so.3-x86_64-linux-gnu"
  cand="$arch_dir/openblas-openmp/$lib"
  if [ -e "$cand" ]; then
    update-alternatives --set "$alt" "$cand" >/dev/null 2>&1 || true
  fi
done
echo "setup.sh: system packages ready"

# ONNX Runtime for the tests and `eval --runtime onnx`: onnxruntime-node at the
# version scripts/onnx/package-lock.json pins, its CPU library inside the
# package. --ignore-scripts: its install script only fetches GPU parts from
# outside the npm registry (and fails here).
onnx_dir="$(cd "$(dirname "$0")" && pwd)/onnx"
if [ ! -f "$onnx_dir/node_modules/onnxruntime-node/package.json" ]; then
  echo "setup.sh: installing onnxruntime-node into $onnx_dir/node_modules"
  (cd "$onnx_dir" && npm ci --ignore-scripts --no-audit --no-fund)
fi
echo "setup.sh: ONNX Runtime ready ($onnx_dir)"
