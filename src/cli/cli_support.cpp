#include "src/cli/cli_support.h"

#include <CLI/CLI.hpp>

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <system_error>
#include <sstream>

#include "stablebc/common/error.h"
#include "stablebc/sources/data_source.h"
#include "stablebc/training/train_run.h"
#include "stablebc/training/train_settings.h"

namespace stablebc::cli {

namespace {

// "-12", "007": an optional sign and digits only (the form an integer flag takes).
bool looks_integral(const std::string& v) {
  const size_t start = !v.empty() && (v[0] == '-' || v[0] == '+') ? 1 : 0;
  return v.size() > start && v.find_first_not_of("0123456789", start) == std::string::npos;
}

// Integer flags are range-checked on their text: CLI11 would clamp
// 99999999999999999999 to the largest int64 and wrap -1 into a uint64.
CLI::Validator number_check(bool allow_zero) {
  const std::string what = allow_zero ? "a number >= 0" : "a positive number";
  return CLI::Validator(
      [allow_zero, what](std::string& value) -> std::string {
        if (looks_integral(value)) {
          errno = 0;
          const long long v = std::strtoll(value.c_str(), nullptr, 10);
          if (errno == ERANGE)
            return "expected " + what + " of at most 9223372036854775807, got " + value;
          if (!(allow_zero ? v >= 0 : v > 0)) return "expected " + what + ", got " + value;
          value = std::to_string(v);  // CLI11 reads "010" as octal 8; it means 10
          return std::string();
        }
        char* end = nullptr;
        const double v = std::strtod(value.c_str(), &end);
        const bool ok = end != value.c_str() && *end == '\0' && std::isfinite(v) &&
                        (allow_zero ? v >= 0 : v > 0);
        return ok ? std::string() : "expected " + what + ", got " + value;
      },
      allow_zero ? "NONNEGATIVE" : "POSITIVE");
}

CLI::Validator seed_check() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        const std::string what = "expected an integer from 0 to 18446744073709551615, got " + value;
        if (value.empty() || value.find_first_not_of("0123456789") != std::string::npos) return what;
        errno = 0;
        const unsigned long long v = std::strtoull(value.c_str(), nullptr, 10);
        if (errno == ERANGE) return what;
        value = std::to_string(v);  // decimal, whatever CLI11 would make of a leading 0
        return std::string();
      },
      "SEED");
}

// An output path: not empty, and not the root folder however it is spelled
// ("/", "//", "/tmp/..", "../../.." from near the root).
CLI::Validator output_check() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        if (value.empty()) return "expected a path to write to, got an empty one";
        std::error_code ec;
        const auto resolved = std::filesystem::weakly_canonical(std::filesystem::absolute(value, ec), ec);
        if (!ec && resolved == resolved.root_path())
          return "refusing to write into the root folder (" + value + " is " + resolved.string() + ")";
        return std::string();
      },
      "PATH");
}

}  // namespace

const CLI::Validator& output_path() {
  static const CLI::Validator v = output_check();
  return v;
}

const CLI::Validator& positive() {
  static const CLI::Validator v = number_check(false);
  return v;
}

const CLI::Validator& non_negative() {
  static const CLI::Validator v = number_check(true);
  return v;
}

const CLI::Validator& seed_value() {
  static const CLI::Validator v = seed_check();
  return v;
}

std::string set_assignments(const std::vector<std::string>& assignments, const std::string& base) {
  const std::string given = training::settings_from_assignments(assignments);
  training::TrainRunConfig scratch;  // the values alone, checked as config.json's would be
  try {
    training::apply_config_json(scratch, given, "--set");
  } catch (const InputError& e) {
    throw UsageError(e.what());
  }
  return training::settings_from_assignments(assignments, base);
}

std::vector<int64_t> parse_int_list(const std::string& text, const std::string& flag) {
  std::vector<int64_t> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    size_t used = 0;
    long long v = 0;
    try {
      v = std::stoll(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || v <= 0)
      throw UsageError(flag + ": expected positive integers separated by commas, got '" + text + "'");
    values.push_back(v);
  }
  if (values.empty()) throw UsageError(flag + ": expected at least one value");
  return values;
}

std::string reference_data_dir() {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path() / STABLEBC_REFERENCE_FROM_BINDIR;
    if (fs::is_directory(installed, ec)) return installed.string();
  }
  return std::string(STABLEBC_SOURCE_DIR) + "/datasets/reference";
}

void add_data_file_options(CLI::App& cmd, DataFileArgs& args) {
  cmd.add_option("--format", args.format,
                 "Layout of --data: csv, rows-json, or the HDF5 layouts robomimic, d4rl, minari (auto: HDF5 files "
                 "by their structure, .json as rows-json, else CSV)")
      ->check(CLI::IsMember(sources::format_names()))
      ->capture_default_str();
  cmd.add_option("--x", args.x,
                 "HDF5: datasets of the robot state, comma-separated, concatenated in order; a column range as in "
                 "Python, e.g. obs/robot0_joint_pos or observations[0:7] (default: observations; robomimic: "
                 "required unless the file names its keys)");
  cmd.add_option("--y", args.y, "HDF5: datasets of the environment state (default: none)");
  cmd.add_option("--u", args.u, "HDF5: datasets of the action (default: actions)");
  cmd.add_option("--filter", args.filter, "robomimic: only the demonstrations listed in mask/<FILTER> (e.g. train)");
}

sources::DataSource data_source(const std::string& path, const DataFileArgs& args, int64_t demos) {
  sources::DataSource s;
  s.path = path;
  s.format = sources::parse_format(args.format);
  s.x = args.x;
  s.y = args.y;
  s.u = args.u;
  s.filter = args.filter;
  s.demos = demos;
  return s;
}

namespace {

// Ends the process with `message` unless destroyed within `seconds`.
class Watchdog {
 public:
  Watchdog(double seconds, std::string message) : message_(std::move(message)) {
    thread_ = std::thread([this, seconds] {
      std::unique_lock<std::mutex> lock(mutex_);
      if (!done_cv_.wait_for(lock, std::chrono::duration<double>(seconds), [this] { return done_; })) {
        const std::string line = "stablebc: error: " + message_ + "\n";
        (void)!::write(2, line.data(), line.size());
        ::_exit(kExitFailure);
      }
    });
  }
  ~Watchdog() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    done_cv_.notify_one();
    thread_.join();
  }
  Watchdog(const Watchdog&) = delete;
  Watchdog& operator=(const Watchdog&) = delete;

 private:
  std::string message_;
  std::mutex mutex_;
  std::condition_variable done_cv_;
  bool done_ = false;
  std::thread thread_;
};

}  // namespace

sources::LoadedData load_data_file(const sources::DataSource& source, const datasets::CsvLoadOptions& csv) {
  if (!sources::reads_as_hdf5(source)) return sources::load_data(source, csv);
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(source.path, ec);
  double seconds = 60.0 + (ec ? 0.0 : static_cast<double>(bytes) / 10e6);
  if (const char* env = std::getenv("STABLEBC_HDF5_SECONDS")) {
    char* end = nullptr;
    const double v = std::strtod(env, &end);
    if (end == env || *end || !(v > 0)) throw UsageError(std::string("STABLEBC_HDF5_SECONDS: expected seconds > 0, got ") + env);
    seconds = v;
  }
  const Watchdog watchdog(seconds, fmt::format("{}: HDF5 has not finished reading it in {:.0f} s; a damaged file can "
                                               "make libhdf5 loop (h5py hangs on such files too)",
                                               source.path, seconds));
  return sources::load_data(source, csv);
}

}  // namespace stablebc::cli
