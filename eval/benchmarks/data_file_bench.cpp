// Loading a demonstration file through the one loader (sources/data_source.h):
// the file named by STABLEBC_BENCH_DATA, its layout detected and its default
// keys taken (D4RL: observations, actions). Reports MB/s of the file's size,
// rows/s and the process's peak resident memory; scripts/bench_data_files.sh
// runs it on a generated 1 GB HDF5 file and on the same data as CSV, each in
// a process of its own so that the peaks do not mix.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "stablebc/sources/data_source.h"

namespace {

void load_data_file(benchmark::State& state) {
  const char* path = std::getenv("STABLEBC_BENCH_DATA");
  if (!path || !*path) {
    state.SkipWithError("set STABLEBC_BENCH_DATA to a data file (scripts/bench_data_files.sh)");
    return;
  }
  stablebc::sources::DataSource source;
  source.path = path;
  int64_t rows = 0;
  for (auto _ : state) {
    const auto loaded = stablebc::sources::load_data(source);
    rows = loaded.data.size();
    benchmark::DoNotOptimize(loaded.data.x.data_ptr());
  }
  const double mb = static_cast<double>(std::filesystem::file_size(path)) / 1e6;
  state.counters["file_MB"] = mb;
  state.counters["MB_per_s"] = benchmark::Counter(mb * static_cast<double>(state.iterations()),
                                                  benchmark::Counter::kIsRate);
  state.counters["rows_per_s"] = benchmark::Counter(static_cast<double>(rows * state.iterations()),
                                                    benchmark::Counter::kIsRate);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  state.counters["peak_RSS_MB"] = static_cast<double>(usage.ru_maxrss) / 1024.0;
}

BENCHMARK(load_data_file)->Name("data_file/load")->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
