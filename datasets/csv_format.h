#pragma once
/// \file
/// The native dataset file: CSV with a header naming the columns
///   episode, t            (both optional)
///   x0.., y0.., u0..      (any order; indices contiguous from 0)
/// Lines starting with '#' and blank lines are ignored. A file of another
/// layout (a robot's own log) loads through CsvColumns, which names the columns
/// that hold x, y, u, the episode and the time step.
#include <string>
#include <vector>

#include "stablebc/datasets/dataset.h"

namespace stablebc::datasets {

/// A user's own CSV layout, by header name. Columns not named here are ignored.
struct CsvColumns {
  std::vector<std::string> x;  ///< robot state columns, in order (x0, x1, ...)
  std::vector<std::string> y;  ///< environment state columns (may be empty)
  std::vector<std::string> u;  ///< action columns (may be empty with require_actions = false)
  std::string episode;         ///< integer demonstration id; empty: one episode per row
  std::string t;               ///< integer time step; empty: 0
};

struct CsvLoadOptions {
  int64_t expect_nx = -1;      ///< required number of x columns; -1 accepts any
  int64_t expect_ny = -1;      ///< required number of y columns; -1 accepts any
  int64_t expect_nu = -1;      ///< required number of u columns; -1 accepts any
  bool require_actions = true; ///< false lets files without u columns load (predict)
  CsvColumns columns;          ///< empty x: the native header (episode, t, x<k>, y<k>, u<k>)
};

/// Options for a file of states to feed a policy with nx, ny inputs: the u
/// columns are optional (predict, inspect).
CsvLoadOptions states_for_policy(int64_t nx, int64_t ny);

/// Loads `path`. Every problem (missing file, ragged row, non-number, NaN or inf,
/// no rows, missing or gapped column index, wrong dimensions) throws InputError
/// naming the file and, where there is one, the line and column.
Dataset load_csv(const std::string& path, const CsvLoadOptions& options = {});

/// Writes `data` (with episode and t columns) atomically; floats are printed
/// with 17 significant digits so that load_csv(save_csv(d)) == d exactly.
void save_csv(const Dataset& data, const std::string& path);

}  // namespace stablebc::datasets
