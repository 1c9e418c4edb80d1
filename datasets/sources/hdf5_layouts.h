#pragma once
/// \file
/// The three HDF5 layouts of demonstrations (robomimic, D4RL, Minari), read
/// into the one dataset type; used by load_data (data_source.h).
#include <string>
#include <vector>

#include "stablebc/datasets/dataset.h"
#include "stablebc/sources/data_source.h"
#include "stablebc/sources/hdf5_file.h"

namespace stablebc::sources {

/// The layout of an open file from its structure; InputError listing the
/// root's members when it is none of the three.
Format detect_layout(const H5File& file);

struct Hdf5Read {
  datasets::Dataset data;
  std::vector<KeyRange> x, y, u;    ///< the keys read (the layout's defaults filled in)
  std::vector<std::string> demos;   ///< the demonstrations taken, by group name (D4RL: "episode_<k>")
  int64_t demos_in_file = 0;        ///< before the filter and the count
  std::string env_args;             ///< robomimic's data attribute env_args, as stored
};

/// Reads `layout` (not kAuto) from `file` as `source` asks. `require_actions`
/// false lets a file without the action key load (predict, inspect).
Hdf5Read read_layout(const H5File& file, Format layout, const DataSource& source, bool require_actions);

}  // namespace stablebc::sources
