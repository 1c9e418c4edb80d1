#!/bin/sh
# Throughput and peak memory of the one dataset loader on a large file: a
# D4RL-layout HDF5 file of ROWS rows (default 4,000,000: 1.15 GB of float32
# observations [ROWS, 64], actions [ROWS, 8] and episode ends every 1000 rows)
# generated with h5py, and the same data as the project's CSV (written by
# `stablebc import`). Each is loaded in a process of its own by
# build/stablebc_bench's data_file/load. Prints one line per file.
#
#   sh scripts/bench_data_files.sh            # after sh scripts/build.sh
#   ROWS=400000 KEEP=1 sh scripts/bench_data_files.sh
#   CSV=0 sh scripts/bench_data_files.sh      # the HDF5 file only
set -eu
. "$(dirname "$0")/bench_common.sh"
bench=build/stablebc_bench
need_built "$bench"
rows=${ROWS:-4000000}
make_work
dir=$work
echo "writing $dir/big.hdf5 ($rows rows) ..." >&2
/usr/bin/python3 - "$dir/big.hdf5" "$rows" <<'PY'
import sys
import h5py
import numpy as np
path, n = sys.argv[1], int(sys.argv[2])
rng = np.random.default_rng(0)
chunk = 250_000
with h5py.File(path, "w") as f:
    obs = f.create_dataset("observations", (n, 64), dtype="f4")
    act = f.create_dataset("actions", (n, 8), dtype="f4")
    for s in range(0, n, chunk):
        e = min(n, s + chunk)
        obs[s:e] = rng.standard_normal((e - s, 64), dtype=np.float32)
        act[s:e] = rng.standard_normal((e - s, 8), dtype=np.float32)
    ends = np.zeros(n, dtype=bool)
    ends[999::1000] = True
    f["terminals"] = ends
    f["timeouts"] = np.zeros(n, dtype=bool)
PY
files=big.hdf5
if [ "${CSV:-1}" != 0 ]; then
  echo "writing $dir/big.csv (the same data) ..." >&2
  build/stablebc import --format d4rl "$dir/big.hdf5" "$dir/big.csv" >&2
  files="big.hdf5 big.csv"
fi
for file in $files; do
  STABLEBC_BENCH_DATA="$dir/$file" "$bench" --benchmark_filter='^data_file/load' --benchmark_format=json \
    >"$dir/$file.json" || { echo "bench_data_files.sh: loading $file failed" >&2; exit 1; }
  /usr/bin/python3 - "$dir/$file.json" "$file" <<'PY'
import json, sys
b = json.load(open(sys.argv[1]))["benchmarks"][0]
print(f"{sys.argv[2]}: {b['file_MB']:.0f} MB in {b['real_time']:.2f} s: {b['MB_per_s']:.0f} MB/s, "
      f"{b['rows_per_s'] / 1e6:.2f} M rows/s, peak RSS {b['peak_RSS_MB']:.0f} MB")
PY
done
