#pragma once
/// \file
/// The settings that define a grid of runs (what a results folder's
/// experiment.json holds and `reproduce --config` reads), as one typed struct
/// with one reader, one writer and one comparison.
#include <cstdint>
#include <string>
#include <vector>

#include "stablebc/tasks/task.h"

namespace stablebc::experiments {

struct GridSettings {
  std::vector<int64_t> demos = {2, 5, 10, 20};  ///< data amounts, in the task's unit (TaskInfo::data_unit)
  int64_t reps = 10;                             ///< repetitions of the whole pipeline
  std::vector<std::string> algorithms;           ///< empty: the task's default_algorithms()
  uint64_t seed = 0;                             ///< base seed of every run's seeds
  int64_t epochs = 0;                            ///< 0: the task's default
  int64_t rollouts = 0;                          ///< evaluation rollouts per test; 0: the task's default
  /// Training settings over every run's (task defaults, then the algorithm's
  /// own): a JSON object of config.json keys (training/train_settings.h),
  /// e.g. {"lambda1_a2": 1}. Keys that name the run (task, algorithm, loss,
  /// seed, ...) are refused.
  std::string training = "{}";
  tasks::Draw subject_draw = tasks::Draw::kWithReplacement;  ///< tasks with subjects: how rows are drawn
};

/// The grid's settings as JSON, the format of experiment.json and of
/// `reproduce --config`: task, demos, reps, algorithms, seed, epochs,
/// rollouts, training, subject_draw.
std::string reproduce_settings_json(const std::string& task, const GridSettings& settings);

/// Applies such JSON (all keys or some) over `settings` and returns the task
/// it names (empty if none). InputError naming `source` and the key for an
/// unknown key or a bad value.
std::string apply_reproduce_settings(GridSettings& settings, const std::string& json_text,
                                     const std::string& source);

/// `training` in its one canonical form (a compact JSON object, keys
/// sorted), so that two grids with the same settings compare equal.
/// UsageError for a key that names the run, InputError naming `source` for
/// anything that is not a JSON object.
std::string canonical_training(const std::string& training, const std::string& source);

/// A setting in which two grids of one folder may not differ (the marker's
/// key, how the command line says it, and both values as JSON).
struct GridDifference {
  std::string key, flag, was, now;
};
/// The run-defining settings `now` changes from `was`: the seed, epochs,
/// rollouts, training settings and subject draw (the amounts, repetitions
/// and algorithms may grow and shrink: each run is its own record).
std::vector<GridDifference> run_defining_differences(const GridSettings& was, const GridSettings& now);

}  // namespace stablebc::experiments
