#pragma once
/// \file
/// The one dataset loader of the command line and the library: a file of
/// demonstrations in any layout the toolkit reads, chosen by `format` or
/// detected from the file.
///
///   csv        the native CSV (datasets/csv_format.h), or a robot's own CSV
///   rows-json  the authors' Python reference (datasets/rows_json.h)
///   robomimic  HDF5: data/demo_N/{obs/<key>, actions, ...}, mask/<filter>
///   d4rl       HDF5: observations, actions, terminals, timeouts at the root
///   minari     HDF5: episode_K/{observations (N+1 rows), actions, ...}
///
/// In an HDF5 file, `x`, `y` and `u` name the datasets that make the robot
/// state, the environment state and the action: comma-separated keys (paths
/// relative to a demonstration's group, or to the root for D4RL),
/// concatenated in that order, each optionally a column range as in Python,
/// `observations[0:7]`. Every problem is an InputError naming the file and
/// the dataset's path (and, for a NaN, the demonstration and the row).
#include <cstdint>
#include <string>
#include <vector>

#include "stablebc/datasets/csv_format.h"
#include "stablebc/datasets/dataset.h"
#include "stablebc/datasets/rows_json.h"

namespace stablebc::sources {

enum class Format { kAuto, kCsv, kRowsJson, kRobomimic, kD4rl, kMinari };
/// "auto", "csv", "rows-json", "robomimic", "d4rl", "minari"; UsageError otherwise.
Format parse_format(const std::string& name);
std::string to_string(Format format);
/// The names parse_format accepts.
std::vector<std::string> format_names();

/// One dataset of an HDF5 file and the columns taken from it.
struct KeyRange {
  std::string path;    ///< e.g. "obs/robot0_joint_pos"
  int64_t begin = 0;   ///< first column
  int64_t end = -1;    ///< one past the last; -1: to the last column
  std::string text() const;  ///< as written, "observations[0:7]"
};
/// "a,b[0:3],c[2:]" as key ranges; UsageError on a malformed one.
std::vector<KeyRange> parse_keys(const std::string& text);
/// The keys as parse_keys reads them, comma-separated.
std::string keys_text(const std::vector<KeyRange>& keys);

struct DataSource {
  std::string path;
  Format format = Format::kAuto;  ///< kAuto: HDF5 files by their structure, else CSV by extension .json: rows-json
  std::string x, y, u;            ///< HDF5 keys (parse_keys); empty: the layout's default
  std::string filter;             ///< robomimic: the demonstrations listed in mask/<filter>
  int64_t demos = 0;              ///< the first this many demonstrations; 0: all
  datasets::RowsJsonLayout rows_json;  ///< rows-json: the dimensions of a row
};

struct LoadedData {
  datasets::Dataset data;
  Format format = Format::kCsv;  ///< the layout it was read as
  /// What the data was, as JSON for a run's config.json: the file, layout,
  /// keys, filter, demonstrations taken and the file's own metadata
  /// (robomimic's env_args). Empty for the native CSV.
  std::string origin_json;
};

/// Loads `source`. `csv` gives a task's expected dimensions (checked for
/// every layout) and, for CSV files, the columns to read.
LoadedData load_data(const DataSource& source, const datasets::CsvLoadOptions& csv = {});

/// Whether `path` starts with the HDF5 signature (a missing file: false).
bool is_hdf5_file(const std::string& path);
/// Whether load_data reads `source` through HDF5: an HDF5 layout given, or
/// (format auto) a name ending in .h5, .hdf5, .hdf or .he5 or the HDF5 signature.
bool reads_as_hdf5(const DataSource& source);

/// How a dataset's x and y are named in a robomimic file it is written to.
struct RobomimicNames {
  std::string x_key = "robot_state";  ///< obs/<x_key>
  std::string y_key = "env_state";    ///< obs/<y_key> (written only if ny > 0)
  std::string env_name = "stablebc";  ///< env_args' env_name
  std::string env_kwargs_json = "{}"; ///< env_args' env_kwargs: the task's settings
};

/// Writes `data` atomically as a robomimic file: data/demo_<i> per episode in
/// order of first appearance with obs/<x_key>, obs/<y_key>, next_obs/ (the
/// next row; the last row repeated), actions, rewards (zeros: the toolkit's
/// demonstrations have none), dones (1 at the last row) and states ([x, y]);
/// data's attributes total and env_args, and the keys to read it back with.
/// Loading the file gives `data` again bit for bit when its episode ids are
/// 0, 1, ... and t counts 0, 1, ... within each.
void save_robomimic(const datasets::Dataset& data, const RobomimicNames& names, const std::string& path);

}  // namespace stablebc::sources
