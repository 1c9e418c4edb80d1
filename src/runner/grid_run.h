#pragma once
/// \file
/// One run of a grid: its seeds, its data prepared (collected or reused, the
/// task's shared work on it done), trained, evaluated and recorded, and the
/// command that reruns exactly it.
#include <cstdint>
#include <string>

#include "stablebc/runner/data_plan.h"
#include "stablebc/runner/run_grid.h"
#include "stablebc/runner/run_record.h"
#include "stablebc/training/train_run.h"

namespace stablebc::experiments {

/// Seeds of one run. Algorithms share data, initial weights and test starts
/// within a repetition, so their differences are paired.
uint64_t data_seed(uint64_t base, int64_t demos, int64_t rep);
uint64_t train_seed(uint64_t base, int64_t rep);
uint64_t eval_seed(uint64_t base, int64_t rep);

/// A run's data and training settings, its shared task work done (the visual autoencoder).
struct PreparedRun {
  RunData data;
  training::TrainRunConfig config;
  double seconds = 0;  ///< CPU seconds of the data and the task's work on it
};

/// The run's data and settings, made or reused under the store's file locks.
/// Runs on the calling thread, which must have torch set to one thread.
PreparedRun prepare_run(const RunGrid& grid, const RunKey& key, DataStore& store);

/// Trains and evaluates `key` on what prepare_run made for it; the record is
/// the caller's to save.
RunRecord execute_run(const RunGrid& grid, const RunKey& key, PreparedRun prepared);

/// The command that runs exactly `key` of the grid `options` describes, from
/// inside its results folder (with --out set to "."): every run-defining
/// setting spelled out, so that it needs no file but the binary.
std::string run_command(const std::string& task, const GridSettings& options, const RunKey& key);

/// InputError naming `path` unless `record` is a run of the grid `grid`
/// describes: made by the command run_command gives its key (but for the
/// grid's extent, --demos, --reps and --algs, which may grow) and with the
/// seeds that grid derives. The message names the settings that differ.
void check_record_of_grid(const RunRecord& record, const std::string& path, const std::string& task,
                          const GridSettings& grid);

/// A run's training configuration as its record keeps it: paths inside the
/// results folder (the visual task's encoder) relative to it, so that a record
/// does not depend on where the folder was (a job list's rerun, an image).
std::string record_config(const std::string& config_json, const std::string& out_dir);

}  // namespace stablebc::experiments
