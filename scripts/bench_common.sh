# The preamble the scripts/bench_*.sh benchmarks share, sourced right after
# `set -eu` (`. "$(dirname "$0")/bench_common.sh"`): the repository's root as
# the working folder, the check that what a benchmark runs is built, a work
# folder removed when it exits, and the BLAS its numbers were measured with.
# Messages name the benchmark ($0).
bench_name=$(basename "$0")
cd "$(dirname "$0")/.."

# need_built TOOL...: stop, saying how to build it, unless each TOOL is an executable.
need_built() {
  for tool in "$@"; do
    [ -x "$tool" ] || { echo "$bench_name: $tool not built (run sh scripts/build.sh)" >&2; exit 1; }
  done
}

# make_work: $work, a new temporary folder, removed when the script exits
# unless KEEP is set (a benchmark with more to clean sets its own EXIT trap).
make_work() {
  work=$(mktemp -d)
  [ -n "${KEEP:-}" ] || trap 'rm -rf "$work"' EXIT
}

# The BLAS library the loader resolves (records name their kernels).
blas=$(readlink -f /etc/alternatives/libblas.so.3-x86_64-linux-gnu 2>/dev/null || echo unknown)
