#pragma once
/// \file
/// How a run of an experiment gets its data: a data plan, chosen once per
/// algorithm from what the task and the algorithm are, so that the runner has
/// one path for every task. Four plans:
///
///     fresh demonstrations   data/demos<D>_rep<R>.csv, collected per (D, R)
///     nested prefixes        data/expert_rep<R>.csv: the largest count once per
///                            repetition; a run takes its first D episodes
///     own rounds             data/<alg>_rounds<..>_rep<R>.csv: rounds the algorithm
///                            collects itself (DART) at the grid's counts, same use
///     subject pools          data/subject<K>.csv: one recording per subject; a run
///                            draws its amount from the pooled subjects of its repetition
///
/// Data files are shared by the runs that need them and by parallel jobs: the
/// first job to need one collects it, the others wait for it.
#include <cstdint>
#include <iosfwd>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "stablebc/runner/run_record.h"
#include "stablebc/tasks/task.h"

namespace stablebc {
class FileLock;
}

namespace stablebc::experiments {

/// The data folder of a results folder, shared by parallel jobs.
class DataStore {
 public:
  /// Progress lines go to `log`, serialised by `log_mutex`. `shared_dir`
  /// (may be empty) is another results folder of the same task and seed whose
  /// data files may be reused instead of collected again.
  DataStore(std::string out_dir, std::ostream& log, std::mutex& log_mutex, std::string shared_dir = "");
  const std::string& out_dir() const { return out_dir_; }
  /// When `path` (a file or folder under out_dir) is missing and the shared
  /// folder has it, links (or copies) it in. Call while holding lock_for(path).
  void adopt(const std::string& path);
  /// Held while a file under out_dir is read or made, so that it is made
  /// once, by one thread of one process (the jobs of a job list share folders).
  std::unique_ptr<FileLock> hold(const std::string& path);
  void log(const std::string& line);

 private:
  std::string out_dir_;
  std::string shared_dir_;
  std::ostream& log_;
  std::mutex& log_mutex_;
};

/// A run's demonstrations and the seed they were made with.
struct RunData {
  datasets::Dataset demos;
  uint64_t seed = 0;
};

class DataPlan {
 public:
  virtual ~DataPlan() = default;
  virtual RunData data(const RunKey& key, DataStore& store) const = 0;
  /// Names the data `key` trains on: runs with the same id share it (the
  /// data jobs of a job list collect each id once).
  virtual std::string data_id(const RunKey& key) const = 0;
  /// Whether the data `key` trains on is already in the results folder
  /// `out_dir` (a run killed before its record left it), so that data() would
  /// load it rather than make it: for the plans and ETAs, which count it as
  /// made. By the files' presence (they are written whole or not at all); a
  /// pool on disk is taken to hold the grid's largest count, as it was made.
  virtual bool made(const RunKey& key, const std::string& out_dir) const = 0;
  /// Whether data() takes its files from a shared_data folder where they are
  /// there (DataStore::adopt): all but an algorithm's own rounds, which
  /// depend on its training settings.
  virtual bool adopts() const { return true; }
};

/// The plan for `algorithm` in a grid of `demo_counts` with base seed `seed`:
/// subject pools for tasks with subjects, own rounds for algorithms that
/// collect their own data, nested prefixes for tasks whose data nests, fresh
/// demonstrations otherwise. `learner_epochs` > 0 overrides the epochs of
/// the learners inside own rounds; `draw` is how subject pools draw.
std::unique_ptr<DataPlan> make_data_plan(const tasks::Task& task, const algorithms::Algorithm& algorithm,
                                         const std::vector<int64_t>& demo_counts, uint64_t seed,
                                         int64_t learner_epochs, tasks::Draw draw);

}  // namespace stablebc::experiments
