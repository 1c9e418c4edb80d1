#pragma once
/// \file
/// A task of the paper: what it is (its dimensions, test conditions and
/// metrics, the algorithms it supports: TaskInfo), how its expert
/// demonstrates (collect), its training settings (train_defaults, named once
/// per task) and how an exported policy is tested (evaluate). How a run of an
/// experiment gets its data is the experiment runner's data plan
/// (runner/data_plan.h); what only some tasks can do is a capability
/// (tasks/capabilities.h).
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "stablebc/algorithms/algorithm.h"
#include "stablebc/datasets/csv_format.h"
#include "stablebc/datasets/dataset.h"
#include "stablebc/models/torchscript_export.h"
#include "stablebc/tasks/capabilities.h"
#include "stablebc/training/train_run.h"

namespace stablebc::tasks {

struct EvalOptions {
  int test_case = 1;         ///< the task's test condition
  int64_t rollouts = 100;    ///< independent rollouts
  uint64_t seed = 0;         ///< starts and every random draw of the rollouts
  std::string plot_path;     ///< optional PNG of a few rollouts
  int64_t plotted = 6;       ///< rollouts drawn in the plot
  double action_noise = -1;  ///< test-time action noise where the task has one; < 0: the task's
  std::string video_path;    ///< optional film of the first rollout (tasks with a camera: .avi; the arm's also .png)
};

struct EvalResult {
  int test_case = 1;
  std::string test_name;
  std::vector<double> scores;  ///< one per rollout
  double mean = 0, sem = 0;
  /// Further figures of the evaluation (e.g. failure counts), in display order.
  std::vector<std::pair<std::string, double>> details;
};

/// One test condition and the metric it is scored by.
struct TestCondition {
  int id = 1;
  std::string name;          ///< e.g. "human ignores the car"
  std::string metric;        ///< e.g. "total cost"
  bool lower_is_better = true;
};

/// What a task is, as data.
/// What one run of a task costs on one core, for ordering a grid's runs and
/// for its ETA, planning only: a BC run on `amount` takes a + b * amount^p
/// seconds (fitted to runs on the 2-core machine of this project), a
/// Stable-BC run `stable_bc` times that (the loss's cost depends on the task:
/// the Jacobian's size, the model-based form). An algorithm that trains on
/// more rows (CCIL) costs that of its row_factor times the amount, times its
/// relative_cost (algorithms/algorithm.h). The runner corrects the model by
/// the runs it has measured (runner/run_costs.h).
struct RunCost {
  double a = 20, b = 0.5, p = 1;
  double stable_bc = 2;
};

struct TaskInfo {
  std::string name;
  int64_t nx = 0, ny = 0, nu = 0;
  std::vector<std::string> algorithms;          ///< registered names (algorithms/algorithm.h)
  std::vector<std::string> default_algorithms;  ///< the paper's comparison; empty: all of them
  std::vector<int64_t> default_demos;           ///< the data amounts of the paper's figure
  std::string data_unit = "demonstrations";     ///< what the amounts count, for figures
  std::vector<TestCondition> tests;
  int64_t default_rollouts = 100;               ///< evaluation rollouts per test (the paper's count)
  bool has_camera = false;                      ///< EvalOptions::video_path films it (air hockey's camera, the arm's renderer)
  /// collect(d, seed) is the first d episodes of collect(D, seed) for d < D:
  /// the experiment runner then collects once per repetition.
  bool nested_demos = false;
  /// prepare() trains an autoencoder for the observations; `train --autoencoder` reuses one.
  bool trains_encoder = false;
  /// The published curve to draw dashed in the summary figure: a CSV under the
  /// reference data folder (method,test_case,demos,cost); empty: none.
  std::string paper_curve;
  RunCost cost;  ///< one run's cost, for planning
  /// How the experiment runner stores the expert pool: "csv" or "robomimic" (HDF5).
  std::string pool_format = "csv";
  /// The backend the experiment runner evaluates policies through: "torchscript"
  /// or "runtime" (the allocation-free runtime of the control loops).
  std::string eval_backend = "torchscript";
  /// The known dynamics' step and a small state perturbation, for data transforms (CCIL).
  algorithms::DataContext data_context;
  /// What x and y are, as observation keys of a robomimic file (collect --format robomimic).
  std::string x_name = "robot_state", y_name = "env_state";
};

class Task {
 public:
  explicit Task(TaskInfo info);
  virtual ~Task() = default;

  const TaskInfo& info() const { return info_; }
  const std::string& name() const { return info_.name; }
  int64_t nx() const { return info_.nx; }
  int64_t ny() const { return info_.ny; }
  int64_t nu() const { return info_.nu; }
  const std::vector<std::string>& algorithms() const { return info_.algorithms; }
  const std::vector<std::string>& default_algorithms() const;
  const std::vector<int64_t>& default_demos() const { return info_.default_demos; }
  const std::string& data_unit() const { return info_.data_unit; }
  int64_t default_rollouts() const { return info_.default_rollouts; }
  bool has_camera() const { return info_.has_camera; }
  bool nested_demos() const { return info_.nested_demos; }
  std::vector<int> test_cases() const;
  /// The test condition `test_case`; UsageError naming the valid ones otherwise.
  const TestCondition& test(int test_case) const;
  const std::string& test_name(int test_case) const { return test(test_case).name; }
  const std::string& test_metric(int test_case) const { return test(test_case).metric; }
  bool test_lower_is_better(int test_case) const { return test(test_case).lower_is_better; }

  /// `demos` demonstrations; progress (if any) to `log`.
  virtual datasets::Dataset collect(int64_t demos, uint64_t seed, std::ostream* log) const = 0;
  /// The task's policy and training settings, before the algorithm and the user's overrides.
  virtual training::TrainRunConfig train_defaults() const = 0;
  virtual EvalResult evaluate(models::ExportedPolicy& policy, const EvalOptions& options) const = 0;
  /// Work before training on `demos` (the visual task trains its autoencoder
  /// into work_dir, or reuses the one there or in config.encoder_path, and
  /// points config.encoder_path at it). Progress to `log` (may be null).
  virtual void prepare(training::TrainRunConfig& /*config*/, const datasets::Dataset& /*demos*/,
                       const std::string& /*work_dir*/, std::ostream* /*log*/) const {}
  /// Whether prepare()'s work is already in work_dir (a later prepare()
  /// would reuse it); for plans and ETAs. Tasks without such work: true.
  virtual bool prepared(const std::string& /*work_dir*/) const { return true; }
  /// Throws InputError naming `source` when loaded data breaks the task's
  /// rules beyond its dimensions (e.g. pixel values outside 0..255).
  virtual void validate_data(const datasets::Dataset& /*data*/, const std::string& /*source*/) const {}

  /// Capabilities (tasks/capabilities.h); null where the task has none.
  virtual const SubjectRecordings* subject_recordings() const { return nullptr; }
  virtual const RoundCollection* round_collection() const { return nullptr; }
  virtual const ExpertEvaluation* expert_evaluation() const { return nullptr; }
  virtual const DataPreview* data_preview() const { return nullptr; }

  /// The algorithm `name`; UsageError unless this task supports it.
  const algorithms::Algorithm& algorithm(const std::string& name) const;
  /// Seconds of one core a run of `algorithm` on `amount` takes, its data
  /// apart (RunCost at the algorithm's row_factor times the amount, times its
  /// relative_cost): the model that runner/run_costs.h corrects by measurements.
  double estimated_run_seconds(const std::string& algorithm, int64_t amount) const;
  /// train_defaults() with `algorithm`'s loss applied.
  training::TrainRunConfig train_config(const std::string& algorithm) const;
  /// What `algorithm` trains on, made from the demonstrations.
  datasets::Dataset training_data(const std::string& algorithm, const datasets::Dataset& demos,
                                  uint64_t seed) const;
  /// Loading options that insist on this task's nx, ny and nu.
  datasets::CsvLoadOptions csv_options() const;
  /// Throws InputError unless the policy was exported with this task's dimensions.
  void check_policy(const models::ExportedPolicy& policy) const;

 private:
  TaskInfo info_;
};

std::string task_names();               ///< for help texts
std::vector<std::string> task_list();  ///< for CLI checks

/// "intersection"; throws UsageError for an unknown name.
std::unique_ptr<Task> make_task(const std::string& name);

}  // namespace stablebc::tasks
