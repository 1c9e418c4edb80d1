#pragma once
/// \file
/// The experiment runner: collects, trains and evaluates every (algorithm,
/// demonstrations, repetition) of a task, in parallel single-threaded jobs, with
/// one JSON record per finished run so an interrupted reproduction resumes
/// where it stopped; then writes the summary table and figures.
///
/// Output folder layout:
///
///       experiment.json                 the task this folder belongs to
///       data/demos<D>_rep<R>.csv        demonstrations, shared by all algorithms
///       data/expert_rep<R>.csv          instead, for tasks with nested demonstrations: the
///                                       largest count, every run takes its first D episodes
///       data/<alg>_rounds<..>_rep<R>.csv  data an algorithm collects itself (DART), same use;
///       data/<alg>_rounds<..>_rep<R>_work/ its intermediate learners
///       data/subject<K>.csv             instead, for tasks with subjects: one recording per
///                                       subject (and subject<K>_report.txt), drawn from per run
///       data/demos<D>_rep<R>_prepared/  task work shared by the repetition (visual autoencoder)
///       runs/<alg>/demos<D>_rep<R>/     policy.pt, checkpoint.pt, config.json, loss_curve.csv
///       runs/<alg>/demos<D>_rep<R>.json the run record (experiments/run_record.h)
///       summary.csv, summary.md, figures/<metric>_vs_demos.png
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "stablebc/experiments/run_record.h"
#include "stablebc/tasks/task.h"

namespace stablebc::experiments {

struct ReproduceOptions {
  std::vector<int64_t> demos = {2, 5, 10, 20};  ///< demonstrations per run
  int64_t reps = 10;                             ///< repetitions of the whole pipeline
  std::vector<std::string> algorithms;           ///< empty: the task's default_algorithms()
  int jobs = 0;                                  ///< parallel runs; 0: number of cores
  std::string out_dir = "results/intersection";
  int64_t rollouts = 0;                          ///< evaluation rollouts per test; 0: the task's default
  uint64_t seed = 0;                             ///< base seed of every run's seeds
  int64_t epochs = 0;                            ///< 0: the task's default
  std::string paper_curve;                       ///< CSV (method,test_case,demos,cost) to draw dashed
};

/// The run-defining settings of a reproduction as JSON, the format of the
/// results folder's experiment.json and of `reproduce --config`: task, demos,
/// reps, algorithms, seed, epochs, rollouts.
std::string reproduce_settings_json(const std::string& task, const ReproduceOptions& options);
/// Applies such JSON (all keys or some) over `options` and returns the task it
/// names (empty if none). InputError naming `source` and the key for an
/// unknown key or a bad value.
std::string apply_reproduce_settings(ReproduceOptions& options, const std::string& json_text,
                                     const std::string& source);

/// Seeds of one run. Algorithms share data, initial weights and test starts
/// within a repetition, so their differences are paired.
uint64_t data_seed(uint64_t base, int64_t demos, int64_t rep);
uint64_t train_seed(uint64_t base, int64_t rep);
uint64_t eval_seed(uint64_t base, int64_t rep);

/// Runs what is missing, then writes the summary. Returns every record.
std::vector<RunRecord> reproduce(const tasks::Task& task, const ReproduceOptions& options,
                                 std::ostream& log);

}  // namespace stablebc::experiments
