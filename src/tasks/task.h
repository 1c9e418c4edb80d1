#pragma once
// A task of the paper bundles what the command line and the experiment runner
// need: how to collect demonstrations, the policy and training settings per
// algorithm, the algorithm's training data (e.g. CCIL's augmentation), and the
// evaluation of an exported policy under each test condition.
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "datasets/csv_format.h"
#include "datasets/dataset.h"
#include "models/torchscript_export.h"
#include "src/training/train_run.h"

namespace stablebc::tasks {

struct EvalOptions {
  int test_case = 1;         // the task's test condition
  int64_t rollouts = 100;    // independent rollouts
  uint64_t seed = 0;         // starts and every random draw of the rollouts
  std::string plot_path;     // optional PNG of a few rollouts
  int64_t plotted = 6;       // rollouts drawn in the plot
};

struct EvalResult {
  int test_case = 1;
  std::string test_name;
  std::vector<double> scores;  // one per rollout
  double mean = 0, sem = 0;
};

class Task {
 public:
  virtual ~Task() = default;
  virtual std::string name() const = 0;
  virtual int64_t nx() const = 0;
  virtual int64_t ny() const = 0;
  virtual int64_t nu() const = 0;
  virtual std::vector<std::string> algorithms() const = 0;
  // What `reproduce` runs when no algorithms are named (the paper's comparison).
  virtual std::vector<std::string> default_algorithms() const { return algorithms(); }
  virtual std::vector<int> test_cases() const = 0;
  virtual std::string test_name(int test_case) const = 0;
  virtual std::string metric_name() const = 0;  // e.g. "total cost"
  virtual bool lower_is_better() const = 0;

  // `demos` demonstrations; progress (if any) to `log`.
  virtual datasets::Dataset collect(int64_t demos, uint64_t seed, std::ostream* log) const = 0;
  // The task's settings for `algorithm` (one of algorithms()), before user overrides.
  virtual training::TrainRunConfig train_config(const std::string& algorithm) const = 0;
  // What `algorithm` trains on, made from the demonstrations.
  virtual datasets::Dataset training_data(const std::string& algorithm,
                                          const datasets::Dataset& demos, uint64_t seed) const = 0;
  virtual EvalResult evaluate(models::ExportedPolicy& policy, const EvalOptions& options) const = 0;

  // Throws UsageError unless `algorithm` is one of algorithms().
  void check_algorithm(const std::string& algorithm) const;
  // Loading options that insist on this task's nx, ny and nu.
  datasets::CsvLoadOptions csv_options() const;
  // Throws InputError unless the policy was exported with this task's dimensions.
  void check_policy(const models::ExportedPolicy& policy) const;
};

std::string task_names();  // for help texts

// The algorithm name a task knows for `algorithm` given --ccil-dynamics
// ("known": as is; "learned": ccil -> ccil_learned, ccil_stable_bc ->
// ccil_learned_stable_bc). UsageError for another value.
std::string resolve_ccil_variant(const std::string& algorithm, const std::string& ccil_dynamics);
// "intersection"; throws UsageError for an unknown name.
std::unique_ptr<Task> make_task(const std::string& name);

}  // namespace stablebc::tasks
