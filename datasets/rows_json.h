#pragma once
/// \file
/// Importer for the authors' Python reference layout: a JSON list of rows, each
/// row the concatenation [x..., y..., u...]; the dimensions are given by the user.
#include <string>

#include "stablebc/datasets/dataset.h"

namespace stablebc::datasets {

struct RowsJsonLayout {
  int64_t nx = 0;                 ///< robot state columns
  int64_t ny = 0;                 ///< environment state columns (may be 0)
  int64_t nu = 0;                 ///< action columns
  int64_t steps_per_episode = 0;  ///< >0: rows are grouped into episodes of this length;
                                  // 0: every row is its own episode
};

/// Throws InputError naming the file and the row (1-based) at fault.
Dataset load_rows_json(const std::string& path, const RowsJsonLayout& layout);

/// Writes `data` in the same layout (used to test the importer round trip).
void save_rows_json(const Dataset& data, const std::string& path);

}  // namespace stablebc::datasets
