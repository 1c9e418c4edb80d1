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
#include <functional>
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
  /// Training settings over every run's (task defaults, then the algorithm's
  /// own): a JSON object of config.json keys, e.g. {"lambda1_a2": 1}. Keys that
  /// name the run (task, algorithm, loss, seed, ...) are refused.
  std::string training = "{}";
  tasks::Draw subject_draw = tasks::Draw::kWithReplacement;  ///< tasks with subjects: how rows are drawn
  /// A results folder of the same task, seed and subject draw whose data
  /// files (demonstrations, recordings, prepared work) are reused instead of
  /// collected again: they depend on the seeds only. Empty: none.
  std::string shared_data;
  /// Only these runs of the grid ("stable_bc/demos5_rep3"), and no summary:
  /// one job of a job list. The folder is then shared with the other jobs.
  std::vector<std::string> only;
  bool data_only = false;  ///< with `only`: collect and prepare those runs' data, train nothing
  /// Instead of running: write the job lists of the runs left to do into
  /// this folder (jobs.txt, data.txt, slurm.sbatch, data.sbatch, submit.sh).
  std::string emit_jobs;
  std::string executable = "stablebc";  ///< the binary the job lists call
  /// Called after each finished run with the grid's estimated wall seconds
  /// left, serialised with the progress lines (may be empty).
  std::function<void(const RunRecord&, double seconds_left)> on_run;
};

/// The command that runs exactly `key` of the grid `options` describes, from
/// inside its results folder (with --out set to "."): every run-defining setting spelled
/// out, so that it needs no file but the binary.
std::string run_command(const std::string& task, const ReproduceOptions& options, const RunKey& key);

/// `KEY=VALUE` assignments (`--set`) as a training-settings object: VALUE is
/// read as JSON (a number, a string in quotes, a list) or, failing that, as a
/// comma-separated list of numbers or a bare string. The paper's names
/// lambda1, lambda2 and lambda stand for lambda1_a2, lambda2_eig and
/// lambda2_eig. They go over `base` (an object of the same kind).
/// UsageError naming a malformed assignment.
std::string training_settings_from(const std::vector<std::string>& assignments, const std::string& base = "{}");

/// The run-defining settings of a reproduction as JSON, the format of the
/// results folder's experiment.json and of `reproduce --config`: task, demos,
/// reps, algorithms, seed, epochs, rollouts, training, subject_draw.
std::string reproduce_settings_json(const std::string& task, const ReproduceOptions& options);
/// Applies such JSON (all keys or some) over `options` and returns the task it
/// names (empty if none). InputError naming `source` and the key for an
/// unknown key or a bad value.
std::string apply_reproduce_settings(ReproduceOptions& options, const std::string& json_text,
                                     const std::string& source);

/// A run's training configuration as its record keeps it: paths inside the
/// results folder (the visual task's encoder) relative to it, so that a record
/// does not depend on where the folder was (a job list's rerun, an image).
std::string record_config(const std::string& config_json, const std::string& out_dir);

/// Seeds of one run. Algorithms share data, initial weights and test starts
/// within a repetition, so their differences are paired.
uint64_t data_seed(uint64_t base, int64_t demos, int64_t rep);
uint64_t train_seed(uint64_t base, int64_t rep);
uint64_t eval_seed(uint64_t base, int64_t rep);

/// The order in which the runs left are trained: the smallest data amount
/// first, so that an interrupted grid has whole data points (every algorithm
/// and repetition of the cheap amounts) rather than a scatter; within one
/// amount the costlier algorithms first, so its jobs end close together. The
/// price: the costliest runs of a grid come last, so with more cores than runs
/// left at the end some cores wait for the last large runs.
void schedule_runs(std::vector<RunKey>& runs);

/// Runs what is missing, then writes the summary. Returns every record.
std::vector<RunRecord> reproduce(const tasks::Task& task, const ReproduceOptions& options,
                                 std::ostream& log);

}  // namespace stablebc::experiments
