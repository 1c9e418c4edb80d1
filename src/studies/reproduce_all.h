#pragma once
/// \file
/// A profile (runner/profile.h) run whole: every task's grid one after the
/// other into OUT/TASK/, each a resumable reproduction (runner/reproduce.h)
/// with its summary, then the claims report over the folder
/// (reports/paper_report.h).
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>

#include "stablebc/runner/profile.h"

namespace stablebc::experiments {

struct AllOptions {
  std::string out_dir = "results/paper";
  int jobs = 0;       ///< parallel runs; 0: number of cores
  uint64_t seed = 0;  ///< base seed of every task's runs
  int64_t epochs = 0;    ///< 0: each task's; else every training's (a smoke test of the pipeline)
  int64_t rollouts = 0;  ///< 0: each task's
  bool plan_only = false;  ///< print the plan and stop
  std::string reference_dir;  ///< where the paper's published curves are (drawn dashed); empty: none
  /// Called after each finished run (tests use it to stop a reproduction midway).
  std::function<void(size_t done, size_t total)> on_run;
};

/// Prints the plan (runs per task, already finished, estimated time, data
/// items to make), then runs every task's grid, one progress line per
/// finished run with the ETA over the whole profile, and at the end writes
/// the claims report over the whole folder (reports/paper_report.h).
/// InputError before anything runs, naming every folder and finished record
/// a task's reproduction would refuse (all of them, after the plan). A task
/// whose runs fail keeps its finished records and leaves the later tasks to
/// run; its first failure is rethrown after the report.
void reproduce_all(const Profile& profile, const AllOptions& options, std::ostream& log);

}  // namespace stablebc::experiments
