#pragma once
/// \file
/// What a grid's runs cost on this machine, for their order and the plans
/// and ETAs of `reproduce`: the task's model (Task::estimated_run_seconds),
/// corrected by the runs of the grid already measured. The model is fitted
/// once per task and misses by 2-4x where its form does not fit (the arm's
/// CCIL + Stable-BC at 100 demonstrations: 340 s by the model fitted at 20,
/// about 1,200 s measured; 872 s after its refit to the whole grid), so a
/// resumed grid plans with what its own records say. Data is not a run's
/// cost here: the pool's ETA and the `--all` plan count it apart (RunEta).
#include <map>
#include <string>
#include <utility>

#include "stablebc/runner/run_record.h"

namespace stablebc::tasks {
class Task;
}

namespace stablebc::experiments {

class RunCosts {
 public:
  explicit RunCosts(const tasks::Task& task) : task_(task) {}
  RunCosts(const tasks::Task&&) = delete;  // it keeps a reference to the task
  /// A finished run and its measured seconds (training and evaluation, the
  /// runs' share; their data is the ETA's, RunEta).
  void measured(const RunKey& key, double seconds);
  void measured(const RunRecord& record) { measured(record.key, record.train_eval_seconds()); }
  /// Seconds of one core for `key`: the mean of the measured runs of its
  /// algorithm and amount; else the model times the ratio of the measured
  /// runs of its algorithm to their model, else of every measured run; the
  /// model alone while none is measured.
  double seconds(const RunKey& key) const;

 private:
  struct Sum {
    double measured = 0, modelled = 0;
    int runs = 0;
  };
  double model(const RunKey& key) const;

  const tasks::Task& task_;
  std::map<std::pair<std::string, int64_t>, Sum> of_run_;  // (algorithm, amount)
  std::map<std::string, Sum> of_algorithm_;
  Sum all_;
};

}  // namespace stablebc::experiments
