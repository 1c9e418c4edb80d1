#pragma once
/// \file
/// A sweep of training settings (the loss weights, the stability criterion)
/// through the experiment runner: one reproduction per value, each resumable
/// in its own folder, plus a BC baseline trained once, all on the same data
/// (collected by the first point, linked into the others); then the task's metric
/// against each value (mean and SEM over repetitions, the task's default
/// marked, paired t-tests against the baseline).
///
/// Output folder layout:
///
///       sweep.json                      the sweep this folder belongs to
///       KEY=VALUE/                      a results folder (runner/reproduce.h)
///       baseline/                       the baseline algorithm's results folder
///       sweep.csv                       key,value,demos,test_case,mean,sem,n,p_vs_baseline,p_vs_default
///       sweep.md                        the same as tables
///       figures/sweep_<key>.png         each test's metric against the value
#include <iosfwd>
#include <string>
#include <vector>

#include "stablebc/runner/reproduce.h"
#include "stablebc/tasks/task.h"

namespace stablebc::experiments {

struct SweepParameter {
  std::string key;                  ///< a key of config.json, e.g. lambda2_eig
  std::vector<std::string> values;  ///< as given, e.g. "0", "0.1", "discrete"
};

/// "KEY=V1,V2,...": the paper's names lambda1, lambda2 and lambda stand for
/// lambda1_a2, lambda2_eig, lambda2_eig. UsageError for a malformed text or a
/// repeated value.
SweepParameter parse_sweep_parameter(const std::string& text);

struct SweepOptions {
  /// demos, reps, seed, epochs, rollouts, jobs, training and subject_draw of
  /// every point; out_dir is the sweep's folder. Its algorithms are ignored.
  ReproduceOptions base;
  std::string algorithm = "stable_bc";  ///< the algorithm whose settings are swept
  std::string baseline = "bc";          ///< trained once for comparison; empty: none
  SweepParameter parameter;
};

/// One point of the sweep's table.
struct SweepRow {
  std::string value;  ///< "baseline" for the baseline's rows
  int64_t demos = 0;
  int test_case = 0;
  double mean = 0, sem = 0;
  int64_t n = 0;
  double p_vs_baseline = 1;  ///< paired over repetitions; 1 without a baseline
  double p_vs_default = 1;   ///< paired against the point at the task's default value; 1 at it or without it
};

/// Runs what is missing (each point a reproduction into out_dir/KEY=VALUE),
/// then writes sweep.csv, sweep.md and the figure. Returns the table.
std::vector<SweepRow> sweep(const tasks::Task& task, const SweepOptions& options, std::ostream& log);

}  // namespace stablebc::experiments
