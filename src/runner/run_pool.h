#pragma once
/// \file
/// The runs left of a grid on a pool of single-threaded workers, one record
/// saved as each finishes, with a progress line per run and an ETA over the
/// whole grid (runner/run_eta.h).
#include <iosfwd>
#include <vector>

#include "stablebc/common/error.h"
#include "stablebc/runner/run_costs.h"
#include "stablebc/runner/run_grid.h"
#include "stablebc/runner/run_record.h"

namespace stablebc::experiments {

class RunEta;

/// Runs failing in a row stopped the pool: their cause is likely not one
/// run's (a full disk, a broken build), so `reproduce --all` stops there too.
class GridStopped : public Error {
 public:
  using Error::Error;
};

/// Runs `todo` in its order on the grid's jobs (0: every core), each worker
/// with torch on one thread. `records` holds the grid's records made before
/// (they count in the progress, and the data they made is there for the
/// ETA) and gets each run's record appended as it is saved, so that it holds
/// every saved record when the pool throws too; `costs` estimates the runs
/// left. The
/// pool goes on past a failed run (a line in the log names it; no record is
/// saved for it; the runs sharing data whose making failed fail at once) and
/// rethrows the first failure once the others are done. Three failures in a
/// row, with no run finishing between them, stop it early (runs under way
/// finish): GridStopped. An exception from the options' on_run stops it too
/// and is rethrown.
void run_pool(const RunGrid& grid, const RunCosts& costs, const std::vector<RunKey>& todo,
              std::vector<RunRecord>& records, std::ostream& log);

/// The parallel jobs that `jobs` asks for (0: one per core), at least one.
int job_count(int jobs);

/// Puts a grid on `eta`: the data items its `finished` records used (at what
/// those records say they cost, which prices the items of their kind), and
/// the runs `left` at `costs`' estimates with the items they need, an item
/// already on disk (RunGrid::shared_item_made) counted as made. The pool's
/// ETA and the `--all` plan both start from it.
void plan_eta(RunEta& eta, const RunGrid& grid, const RunCosts& costs, const std::vector<RunRecord>& finished,
              const std::vector<RunKey>& left);

/// Only the data of `todo` (collected, prepared), on this thread: a job
/// list's data step.
void prepare_data(const RunGrid& grid, const std::vector<RunKey>& todo, std::ostream& log);

}  // namespace stablebc::experiments
