#pragma once
/// \file
/// The runs left of a grid on a pool of single-threaded workers, one record
/// saved as each finishes, with a progress line per run and an ETA over the
/// whole grid (runner/run_eta.h).
#include <iosfwd>
#include <vector>

#include "stablebc/runner/run_grid.h"
#include "stablebc/runner/run_record.h"

namespace stablebc::experiments {

/// Runs `todo` in its order on the grid's jobs (0: every core), each worker
/// with torch on one thread, and returns their records. `finished` are the
/// grid's records made before (they count in the progress, and the data they
/// made is there for the ETA). The first failure stops the pool (runs under
/// way finish) and is rethrown.
std::vector<RunRecord> run_pool(const RunGrid& grid, const std::vector<RunKey>& todo,
                                const std::vector<RunRecord>& finished, std::ostream& log);

/// Only the data of `todo` (collected, prepared), on this thread: a job
/// list's data step.
void prepare_data(const RunGrid& grid, const std::vector<RunKey>& todo, std::ostream& log);

}  // namespace stablebc::experiments
