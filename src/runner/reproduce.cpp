#include "stablebc/runner/reproduce.h"

#include <algorithm>
#include <exception>
#include <filesystem>
#include <ostream>
#include <utility>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/runner/experiment_folder.h"
#include "stablebc/runner/job_lists.h"
#include "stablebc/runner/run_grid.h"
#include "stablebc/runner/run_pool.h"

namespace stablebc::experiments {

void schedule_runs(const RunCosts& costs, std::vector<RunKey>& runs) {
  auto cost = [&](const RunKey& k) { return costs.seconds(k); };
  std::stable_sort(runs.begin(), runs.end(), [&](const RunKey& a, const RunKey& b) {
    if (a.amount != b.amount) return a.amount < b.amount;
    return cost(a) > cost(b);
  });
}

std::vector<RunRecord> reproduce(const tasks::Task& task, const ReproduceOptions& options, std::ostream& log) {
  const RunGrid grid(task, options);
  const auto& o = grid.options();
  const ExperimentFolder folder(o.out_dir);
  folder.refuse_foreign();  // before the lock, which would leave a file in it
  // The single-run jobs of a job list share the folder; a whole reproduction owns it.
  const auto owner = folder.lock("stablebc reproduce --task " + task.name(),
                                 grid.partial() ? FolderLock::Mode::kShared : FolderLock::Mode::kExclusive);
  folder.claim(task.name(), o);
  // What interrupted runs left (kill -9) in runs/, which only runs write: with
  // the folder held alone, no run is writing there now. (report and inspect
  // write figures and stability.csv without the lock: those are not swept.)
  if (!grid.partial()) sweep_temporaries(o.out_dir + "/runs");
  // The finished runs read back (a corrupt record stops here with its name), the rest to do.
  std::vector<RunRecord> records;
  std::vector<RunKey> todo;
  RunCosts costs(task);
  for (const auto& key : grid.runs()) {
    if (std::filesystem::exists(folder.record_path(key))) {
      records.push_back(folder.record(task.name(), key, o));
      costs.measured(records.back());
    } else {
      todo.push_back(key);
    }
  }
  schedule_runs(costs, todo);
  if (!o.emit_jobs.empty()) {
    write_job_lists(task, o, todo, grid.plans(), log);
  } else if (o.data_only) {
    prepare_data(grid, todo, log);
  } else {
    const size_t grid_runs = records.size() + todo.size();  // the pool appends to records
    try {
      run_pool(grid, costs, todo, records, log);
    } catch (...) {
      if (o.on_runs_failed) {
        try {
          o.on_runs_failed(records, grid_runs);
        } catch (const std::exception& e) {
          log << "[reproduce] the summary of the saved runs failed: " << one_line_message(e) << "\n";
        } catch (...) {
          log << "[reproduce] the summary of the saved runs failed\n";
        }
        log.flush();
      }
      throw;
    }
  }
  return records;
}

}  // namespace stablebc::experiments
