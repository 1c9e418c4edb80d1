#pragma once
/// \file
/// One finished run of an experiment (algorithm, demonstrations, repetition):
/// its seeds, configuration, timings and metrics per test condition, stored as
/// one JSON file written atomically. A run whose record exists is never repeated.
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace stablebc::experiments {

/// Which run: an algorithm, a data amount and a repetition.
struct RunKey {
  std::string algorithm;
  /// The data amount in the task's unit (TaskInfo::data_unit): demonstrations,
  /// data points for the visual task, seconds for air hockey. Records and file
  /// names keep the historical word "demos" for it.
  int64_t amount = 0;
  int64_t rep = 0;
  std::string name() const;  ///< the run's file and folder name, e.g. "demos5_rep3"
  std::string id() const;    ///< algorithm/name, e.g. "stable_bc/demos5_rep3"
};

struct TestMetrics {
  double mean = 0, sem = 0;
  int64_t n = 0;
  std::vector<double> scores;
  /// The evaluation's further figures (tasks::EvalResult::details, e.g. the
  /// arm's mean final distance), in its order; records of 0.5 and before have none.
  std::vector<std::pair<std::string, double>> details;
};

struct RunRecord {
  std::string task;
  RunKey key;
  uint64_t data_seed = 0, train_seed = 0, eval_seed = 0;
  std::string config_json;            ///< the resolved training configuration
  /// collect: CPU seconds of the run's data, collected or loaded, and the
  /// task's work on it (the visual autoencoder, trained by the first run of
  /// its data; a run that waits for another's counts no wait). train, eval: wall
  /// seconds of the run's one core.
  double collect_seconds = 0, train_seconds = 0, eval_seconds = 0;
  /// The run's own seconds, its data apart (what run costs and ETAs weigh).
  double train_eval_seconds() const { return train_seconds + eval_seconds; }
  int64_t train_rows = 0;
  double final_loss = 0;
  std::map<int, TestMetrics> tests;   ///< test case -> metrics
  /// The command that reruns exactly this run, from its results folder (or
  /// with another --out); the code it was made with (code_version()); and the
  /// BLAS kernels that computed it (blas_kernels(); empty in records before 0.5).
  std::string command, code, blas;
};

void save_record(const RunRecord& record, const std::string& path);

/// Throws InputError naming the file for unreadable JSON, missing fields, or a
/// record of another task or run than `expected` says.
RunRecord load_record(const std::string& path, const std::string& task, const RunKey& expected);

/// Every record of a results folder (`runs/<alg>/demos<D>_rep<R>.json`), of
/// any grid, sorted by algorithm, amount and repetition; other files are
/// ignored. InputError as load_record for a bad one.
std::vector<RunRecord> load_records(const std::string& results_folder, const std::string& task);

}  // namespace stablebc::experiments
