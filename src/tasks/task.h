#pragma once
/// \file
/// A task of the paper bundles what the command line and the experiment runner
/// need: how to collect demonstrations, the policy and training settings per
/// algorithm, the algorithm's training data (e.g. CCIL's augmentation), and the
/// evaluation of an exported policy under each test condition.
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "stablebc/datasets/csv_format.h"
#include "stablebc/datasets/dataset.h"
#include "stablebc/models/torchscript_export.h"
#include "stablebc/training/train_run.h"

namespace stablebc::tasks {

struct EvalOptions {
  int test_case = 1;         ///< the task's test condition
  int64_t rollouts = 100;    ///< independent rollouts
  uint64_t seed = 0;         ///< starts and every random draw of the rollouts
  std::string plot_path;     ///< optional PNG of a few rollouts
  int64_t plotted = 6;       ///< rollouts drawn in the plot
  double action_noise = -1;  ///< test-time action noise where the task has one; < 0: the task's
  std::string video_path;    ///< optional AVI of the first rollout (tasks with a camera)
};

struct EvalResult {
  int test_case = 1;
  std::string test_name;
  std::vector<double> scores;  ///< one per rollout
  double mean = 0, sem = 0;
  /// Further figures of the evaluation (e.g. failure counts), in display order.
  std::vector<std::pair<std::string, double>> details;
};

class Task {
 public:
  virtual ~Task() = default;
  virtual std::string name() const = 0;
  virtual int64_t nx() const = 0;
  virtual int64_t ny() const = 0;
  virtual int64_t nu() const = 0;
  virtual std::vector<std::string> algorithms() const = 0;
  /// What `reproduce` runs when no algorithms are named (the paper's comparison).
  virtual std::vector<std::string> default_algorithms() const { return algorithms(); }
  /// What the data amounts count, for figures ("demonstrations", "data points").
  virtual std::string data_unit() const { return "demonstrations"; }
  /// The demonstration counts of the paper's figure (`reproduce` without --demos).
  virtual std::vector<int64_t> default_demos() const = 0;
  virtual std::vector<int> test_cases() const = 0;
  virtual std::string test_name(int test_case) const = 0;
  virtual std::string metric_name() const = 0;  ///< e.g. "total cost"
  virtual bool lower_is_better() const = 0;
  /// Tasks whose test cases are different metrics of the same rollouts (air
  /// hockey: hits, direction changes per hit) name each one and its direction.
  virtual std::string test_metric(int /*test_case*/) const { return metric_name(); }
  virtual bool test_lower_is_better(int /*test_case*/) const { return lower_is_better(); }
  /// Evaluation rollouts per test when none are asked for (the paper's count).
  virtual int64_t default_rollouts() const { return 100; }
  /// True for tasks that see through a camera (EvalOptions::video_path).
  virtual bool has_camera() const { return false; }

  /// `demos` demonstrations; progress (if any) to `log`.
  virtual datasets::Dataset collect(int64_t demos, uint64_t seed, std::ostream* log) const = 0;
  /// The task's settings for `algorithm` (one of algorithms()), before user overrides.
  virtual training::TrainRunConfig train_config(const std::string& algorithm) const = 0;
  /// What `algorithm` trains on, made from the demonstrations; by default the
  /// demonstrations themselves (the intersection's CCIL augments them).
  virtual datasets::Dataset training_data(const std::string& algorithm,
                                          const datasets::Dataset& demos, uint64_t seed) const;
  virtual EvalResult evaluate(models::ExportedPolicy& policy, const EvalOptions& options) const = 0;

  /// Work before training on `demos` (the visual task trains its autoencoder
  /// into work_dir, or reuses the one there or in config.encoder_path, and
  /// points config.encoder_path at it). Progress to `log` (may be null).
  virtual void prepare(training::TrainRunConfig& /*config*/, const datasets::Dataset& /*demos*/,
                       const std::string& /*work_dir*/, std::ostream* /*log*/) const {}
  /// Throws InputError naming `source` when loaded data breaks the task's
  /// rules beyond its dimensions (e.g. pixel values outside 0..255).
  virtual void validate_data(const datasets::Dataset& /*data*/, const std::string& /*source*/) const {}

  /// True when collect(d, seed) is the first d episodes of collect(D, seed) for
  /// d < D: the experiment runner then collects once per repetition.
  virtual bool nested_demos() const { return false; }
  /// True for algorithms that collect their own data (DART's noise-injected
  /// rounds) instead of training on the expert's plain demonstrations.
  virtual bool collects_own_data(const std::string& /*algorithm*/) const { return false; }
  /// That data: rounds of demonstrations ending at each count of `rounds`
  /// (ascending; the last is the total). Intermediate learners go to
  /// `work_dir`. The first d episodes of the result are the result for the
  /// rounds up to d. learner_epochs > 0 overrides the learners' training
  /// epochs. Only for algorithms where collects_own_data() is true.
  /// The rounds collect_own uses for `demos` demonstrations when run alone.
  virtual std::vector<int64_t> collection_rounds(const std::string& /*algorithm*/, int64_t demos) const {
    return {demos};
  }
  virtual datasets::Dataset collect_own(const std::string& algorithm, const std::vector<int64_t>& rounds,
                                        uint64_t seed, const std::string& work_dir,
                                        int64_t learner_epochs, std::ostream* log) const;

  /// Tasks whose repetitions are people (air hockey's players, the paper's
  /// subjects): each subject's recording is collected once; repetition `rep`
  /// at data amount `amount` trains on the recordings of subjects_for(amount,
  /// rep), pooled, of which take_amount draws `amount` (e.g. seconds of rows).
  virtual int64_t subjects() const { return 0; }
  virtual std::vector<int64_t> subjects_for(int64_t /*amount*/, int64_t /*rep*/) const { return {}; }
  virtual datasets::Dataset collect_subject(int64_t subject, uint64_t seed, std::ostream* log) const;
  /// UsageError unless the task draws data by amount; InputError naming
  /// `source` when the recording holds less than `amount`.
  virtual datasets::Dataset take_amount(const datasets::Dataset& recording, int64_t amount, uint64_t seed,
                                        const std::string& source) const;

  /// Throws UsageError unless `algorithm` is one of algorithms().
  void check_algorithm(const std::string& algorithm) const;
  /// Loading options that insist on this task's nx, ny and nu.
  datasets::CsvLoadOptions csv_options() const;
  /// Throws InputError unless the policy was exported with this task's dimensions.
  void check_policy(const models::ExportedPolicy& policy) const;
};

std::string task_names();               ///< for help texts
std::vector<std::string> task_list();  ///< for CLI checks

/// The algorithm name a task knows for `algorithm` given --ccil-dynamics
/// ("known": as is; "learned": ccil -> ccil_learned, ccil_stable_bc ->
/// ccil_learned_stable_bc). UsageError for another value.
std::string resolve_ccil_variant(const std::string& algorithm, const std::string& ccil_dynamics);
/// "intersection"; throws UsageError for an unknown name.
std::unique_ptr<Task> make_task(const std::string& name);

}  // namespace stablebc::tasks
