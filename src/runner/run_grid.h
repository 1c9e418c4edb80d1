#pragma once
/// \file
/// A reproduction's grid with its names resolved once: the options
/// normalised (the task's default algorithms and rollouts, each amount and
/// algorithm once, the training settings canonical and checked against every
/// algorithm before the first run), each algorithm's data plan, and the runs
/// `--only` asks for.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "stablebc/runner/data_plan.h"
#include "stablebc/runner/reproduce.h"

namespace stablebc::experiments {

class RunGrid {
 public:
  /// UsageError for a grid that cannot run (no amounts, too many runs, an
  /// `--only` outside it, `--data-only` without `--only`), InputError for a
  /// bad training setting or a `shared_data` folder of another task or seed.
  RunGrid(const tasks::Task& task, ReproduceOptions options);

  const tasks::Task& task() const { return task_; }
  const ReproduceOptions& options() const { return options_; }
  /// The data plan of `algorithm`, one of the grid's.
  const DataPlan& plan(const std::string& algorithm) const { return *plans_.at(algorithm); }
  const std::map<std::string, std::unique_ptr<DataPlan>>& plans() const { return plans_; }
  /// Only some runs (`--only`: one job of a job list, which shares the folder).
  bool partial() const { return !only_.empty(); }
  /// The runs wanted, amount by amount, then repetition, then algorithm.
  std::vector<RunKey> runs() const;
  /// What the first run of `key` pays for beside itself, for the ETA: its
  /// data or, where the task trains an encoder on it (per amount and
  /// repetition, the costlier part), the encoder.
  std::string shared_item(const RunKey& key) const;
  /// Whether shared_item(key) is already in the results folder or in the
  /// shared_data folder it would be adopted from (its data files and the
  /// task's preparation of them; a grid's settings cannot name an encoder):
  /// a run killed before its record left it, and the first run to need it
  /// will load it.
  bool shared_item_made(const RunKey& key) const;

 private:
  const tasks::Task& task_;
  ReproduceOptions options_;
  std::map<std::string, std::unique_ptr<DataPlan>> plans_;
  std::vector<RunKey> only_;
};

/// `ALGORITHM/demosD_repR` as a run key; UsageError otherwise.
RunKey parse_run_id(const std::string& id);

}  // namespace stablebc::experiments
