#pragma once
/// \file
/// An algorithm of the toolkit as data: which loss it trains with, what it
/// does to the demonstrations first, where its data comes from, how it is
/// named in tables and figures and which algorithms it is compared with.
/// Every layer (tasks, the train command, the experiment runner, the summary)
/// asks the registry instead of interpreting names. Adding an algorithm is one
/// file in this folder and one line in registry.cpp.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "stablebc/datasets/dataset.h"
#include "stablebc/training/train_run.h"

namespace stablebc::algorithms {

using training::Loss;  ///< the training loss (the form of Stable-BC is the task's)

/// Where a run's training data comes from.
enum class DataSource {
  kDemonstrations,  ///< the expert's plain demonstrations (possibly transformed)
  kOwnRounds,       ///< rounds the algorithm collects itself with the expert (DART); the task must offer them
};

/// What a data transform needs to know of the task: the known robot dynamics
/// are x(t+1) = x(t) + step * u, and a robot state perturbation of
/// state_noise is small on the task's scale (CCIL's, the state-noise control's).
struct DataContext {
  double step = 1.0;
  double state_noise = 0.2;
};

/// The demonstrations turned into the training data (e.g. CCIL's augmentation).
using DataTransform =
    std::function<datasets::Dataset(const datasets::Dataset& demos, uint64_t seed, const DataContext& context)>;

struct Algorithm {
  std::string name;         ///< on the command line and in record paths, e.g. "ccil_stable_bc"
  std::string label;        ///< in figures, e.g. "CCIL + Stable-BC"
  std::string description;  ///< one line for help texts
  Loss loss = Loss::kBC;
  /// Settings the algorithm changes over the task's (e.g. lambda1 = 0); empty: none.
  std::function<void(training::TrainRunConfig&)> adjust;
  DataTransform transform;  ///< empty: trains on the data as it is
  DataSource data = DataSource::kDemonstrations;
  /// Paired comparisons in the summary: this algorithm minus each of these, where both ran.
  std::vector<std::string> compared_with;
  /// The variant trained with CCIL's learned dynamics model (--ccil-dynamics learned); empty: none.
  std::string learned_dynamics_variant;
  /// Training rows per demonstrated row (CCIL's copies): a run costs what a
  /// plain run of its loss costs on that many times the data (tasks::RunCost).
  double row_factor = 1.0;
  /// Its cost beyond that, relative to a plain run of its loss on as many rows.
  double relative_cost = 1.0;

  /// Applies the loss and the name to a task's training settings.
  void configure(training::TrainRunConfig& config) const;
  /// The training data made from `demos` (the demonstrations themselves without a transform).
  datasets::Dataset training_data(const datasets::Dataset& demos, uint64_t seed,
                                  const DataContext& context = {}) const;
};

/// Every registered algorithm, in the order of tables and figures.
const std::vector<Algorithm>& all_algorithms();
/// The algorithm called `name`; UsageError listing the known names otherwise.
const Algorithm& find_algorithm(const std::string& name);
/// `name` itself, or its learned-dynamics variant when `ccil_dynamics` is
/// "learned" and it has one. UsageError for a value other than known or learned.
std::string with_ccil_dynamics(const std::string& name, const std::string& ccil_dynamics);

}  // namespace stablebc::algorithms
