#pragma once
// Small helpers shared by the subcommands.
#include <cstdint>
#include <string>
#include <vector>

namespace CLI {
class App;
class Validator;
}
namespace stablebc::sources {
struct DataSource;
struct LoadedData;
}
namespace stablebc::datasets {
struct CsvLoadOptions;
}

namespace stablebc::cli {

// Option checks whose failure reads "--epochs: expected a positive number, got -1".
const CLI::Validator& positive();
const CLI::Validator& non_negative();
// A seed: decimal digits, 0 to 2^64 - 1 ("--seed: expected an integer from 0 to ...").
const CLI::Validator& seed_value();

// A path a command writes to (a folder or a file): refuses "" and the root
// folder, so nothing is written outside the place given.
const CLI::Validator& output_path();

// `--set KEY=VALUE ...` over the settings object `base`, each value checked
// by the settings' schema: a bad key or value is a UsageError naming --set.
std::string set_assignments(const std::vector<std::string>& assignments, const std::string& base = "{}");

// "64,64" -> {64, 64}; throws InputError naming `flag` on anything else.
std::vector<int64_t> parse_int_list(const std::string& text, const std::string& flag);

// The folder of the shipped reference data (the paper's published curves):
// <prefix>/share/stablebc/reference next to an installed binary, else the
// source tree's datasets/reference.
std::string reference_data_dir();

// How --data FILE is read (sources/data_source.h): --format and, for HDF5
// files, --x/--y/--u keys and --filter, shared by train, predict, inspect
// and import.
struct DataFileArgs {
  std::string format = "auto", x, y, u, filter;
};
void add_data_file_options(CLI::App& cmd, DataFileArgs& args);
// The source those options describe for `path`; `demos` > 0 takes the first demonstrations.
sources::DataSource data_source(const std::string& path, const DataFileArgs& args, int64_t demos = 0);

// sources::load_data under a watchdog for HDF5 files: a damaged file can make
// libhdf5 itself loop forever (found by fuzzing; h5py hangs on it too), so
// a read that takes longer than 60 s + 1 s per 10 MB of file (or
// STABLEBC_HDF5_SECONDS) ends the process with one line naming the file.
sources::LoadedData load_data_file(const sources::DataSource& source, const datasets::CsvLoadOptions& csv);

// Exit codes: 0 success, 1 a run failed (bad data, diverged), 2 bad arguments.
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

}  // namespace stablebc::cli
