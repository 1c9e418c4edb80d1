#include "stablebc/runner/data_plan.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <ostream>
#include <sstream>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/duration.h"
#include "stablebc/common/error.h"
#include "stablebc/common/folder_lock.h"
#include "stablebc/common/seed.h"
#include "stablebc/datasets/csv_format.h"
#include "stablebc/runner/task_data_file.h"
#include "stablebc/runner/experiment_folder.h"
#include "stablebc/runner/grid_run.h"
#include "stablebc/runner/reproduce.h"

namespace stablebc::experiments {
namespace fs = std::filesystem;
namespace {

// Whether a data file is there; one that cannot be looked at is not.
bool present(const std::string& path) {
  std::error_code ec;
  return fs::exists(path, ec);
}

using Clock = std::chrono::steady_clock;

// Every run collects its own demonstrations, shared by the algorithms of its (demos, rep).
class FreshDemos final : public DataPlan {
 public:
  FreshDemos(const tasks::Task& task, uint64_t seed) : task_(task), seed_(seed) {}
  RunData data(const RunKey& key, DataStore& store) const override {
    RunData d;
    d.seed = data_seed(seed_, key.amount, key.rep);
    const std::string path = ExperimentFolder(store.out_dir()).data_file(key.name() + ".csv");
    const auto held = store.hold(path);
    store.adopt(path);
    if (fs::exists(path)) {
      d.demos = datasets::load_csv(path, task_.csv_options());
    } else {
      d.demos = task_.collect(key.amount, d.seed, nullptr);
      datasets::save_csv(d.demos, path);
    }
    return d;
  }
  std::string data_id(const RunKey& key) const override { return key.name(); }
  bool made(const RunKey& key, const std::string& out_dir) const override {
    return present(ExperimentFolder(out_dir).data_file(key.name() + ".csv"));
  }

 private:
  const tasks::Task& task_;
  uint64_t seed_;
};

// One pool per repetition, as large as the grid's largest count; a run takes
// its first episodes. The pool is the expert's demonstrations (nested tasks)
// or the rounds an algorithm collects itself.
class NestedPool final : public DataPlan {
 public:
  NestedPool(const tasks::Task& task, const algorithms::Algorithm* own, std::vector<int64_t> rounds,
             uint64_t seed, int64_t learner_epochs)
      : task_(task), own_(own), rounds_(std::move(rounds)), seed_(seed), learner_epochs_(learner_epochs) {
    std::sort(rounds_.begin(), rounds_.end());
    rounds_.erase(std::unique(rounds_.begin(), rounds_.end()), rounds_.end());
    name_ = "expert";
    if (own_) {
      name_ = own_->name + "_rounds";
      for (size_t i = 0; i < rounds_.size(); ++i) name_ += (i ? "-" : "") + std::to_string(rounds_[i]);
    }
  }

  RunData data(const RunKey& key, DataStore& store) const override {
    const auto start = Clock::now();
    RunData d;
    d.seed = derive_seed(seed_, own_ ? SeedPurpose::kOwnRounds : SeedPurpose::kNestedPool,
                         {static_cast<uint64_t>(key.rep)});
    const std::string path = pool_path(key, store.out_dir());
    const auto held = store.hold(path);
    if (!own_) store.adopt(path);  // an algorithm's own rounds depend on its training settings
    datasets::Dataset pool;
    if (fs::exists(path)) pool = load_task_data(task_, pool_format(task_), path);
    if (!pool.x.defined() || pool.num_episodes() < key.amount) {
      store.log(fmt::format("[reproduce] collecting {} data of rep {} ({} demonstrations) for {}\n", name_,
                            key.rep, rounds_.back(), key.id()));
      pool = own_ ? task_.round_collection()->collect_rounds(
                        rounds_, d.seed, ExperimentFolder(store.out_dir()).data_file(fmt::format("{}_rep{}_work", name_, key.rep)),
                        learner_epochs_, nullptr)
                  : task_.collect(rounds_.back(), d.seed, nullptr);
      save_task_data(task_, pool, pool_format(task_), path);
      store.log(fmt::format("[reproduce] collected {} ({:.0f} s)\n", path, seconds_since(start)));
    }
    d.demos = datasets::first_episodes(pool, key.amount);
    return d;
  }
  std::string data_id(const RunKey& key) const override { return fmt::format("{}_rep{}", name_, key.rep); }
  bool made(const RunKey& key, const std::string& out_dir) const override {
    return present(pool_path(key, out_dir));
  }
  bool adopts() const override { return own_ == nullptr; }

 private:
  std::string pool_path(const RunKey& key, const std::string& out_dir) const {
    return ExperimentFolder(out_dir).data_file(fmt::format("{}_rep{}{}", name_, key.rep, pool_extension(task_)));
  }

  const tasks::Task& task_;
  const algorithms::Algorithm* own_;  // null: the expert's demonstrations
  std::vector<int64_t> rounds_;
  uint64_t seed_;
  int64_t learner_epochs_;
  std::string name_;
};

// One recording per subject, shared by every run that uses it; a run draws
// its amount from the pooled recordings of its repetition's subjects.
class SubjectPools final : public DataPlan {
 public:
  SubjectPools(const tasks::Task& task, uint64_t seed, tasks::Draw draw)
      : task_(task), subjects_(*task.subject_recordings()), seed_(seed), draw_(draw) {}

  RunData data(const RunKey& key, DataStore& store) const override {
    std::vector<datasets::Dataset> recordings;
    for (int64_t subject : subjects_.subjects_for(key.amount, key.rep))
      recordings.push_back(recording_of(subject, key, store));
    RunData d;
    d.seed = data_seed(seed_, key.amount, key.rep);
    d.demos = subjects_.take_amount(recordings, key.amount, d.seed, draw_, ExperimentFolder(store.out_dir()).data_dir());
    return d;
  }
  std::string data_id(const RunKey& key) const override {
    std::string id = "subjects";
    for (int64_t s : subjects_.subjects_for(key.amount, key.rep)) id += fmt::format("_{}", s + 1);
    return id;
  }
  bool made(const RunKey& key, const std::string& out_dir) const override {
    for (int64_t s : subjects_.subjects_for(key.amount, key.rep))
      if (!present(recording_path(s, out_dir))) return false;
    return true;
  }

 private:
  static std::string recording_path(int64_t subject, const std::string& out_dir) {
    return ExperimentFolder(out_dir).data_file(fmt::format("subject{}.csv", subject + 1));
  }

  datasets::Dataset recording_of(int64_t subject, const RunKey& key, DataStore& store) const {
    const std::string path = recording_path(subject, store.out_dir());
    const auto held = store.hold(path);
    store.adopt(path);
    store.adopt(ExperimentFolder(store.out_dir()).data_file(fmt::format("subject{}_report.txt", subject + 1)));
    if (fs::exists(path)) return datasets::load_csv(path, task_.csv_options());
    store.log(fmt::format("[reproduce] recording subject {} for {}\n", subject + 1, key.id()));
    std::ostringstream report;
    auto recording = subjects_.record_subject(subject, subjects_.recording_amount(),
                                              derive_seed(seed_, SeedPurpose::kSubject, {static_cast<uint64_t>(subject)}),
                                              &report);
    datasets::save_csv(recording, path);
    write_text_atomically(ExperimentFolder(store.out_dir()).data_file(fmt::format("subject{}_report.txt", subject + 1)), report.str());
    return recording;
  }

  const tasks::Task& task_;
  const tasks::SubjectRecordings& subjects_;
  uint64_t seed_;
  tasks::Draw draw_;
};

}  // namespace

DataStore::DataStore(std::string out_dir, std::ostream& log, std::mutex& log_mutex, std::string shared_dir)
    : out_dir_(std::move(out_dir)), shared_dir_(std::move(shared_dir)), log_(log), log_mutex_(log_mutex) {}

void DataStore::adopt(const std::string& path) {
  if (shared_dir_.empty() || fs::exists(path)) return;
  const auto relative = fs::path(path).lexically_relative(out_dir_);
  const auto source = fs::path(shared_dir_) / relative;
  if (relative.empty() || *relative.begin() == ".." || !fs::exists(source)) return;
  fs::create_directories(fs::path(path).parent_path());
  // Hard links where the file system allows them; the data files are only
  // ever replaced by a rename, never written in place, so sharing is safe.
  const auto tmp = fs::path(path).parent_path() / ("." + fs::path(path).filename().string() + ".adopt");
  fs::remove_all(tmp);
  std::error_code linked;
  fs::copy(source, tmp, fs::copy_options::recursive | fs::copy_options::create_hard_links, linked);
  if (linked) {
    fs::remove_all(tmp);
    fs::copy(source, tmp, fs::copy_options::recursive);
  }
  fs::rename(tmp, path);
  log(fmt::format("[reproduce] reusing {} from {}\n", relative.string(), shared_dir_));
}

std::unique_ptr<FileLock> DataStore::hold(const std::string& path) {
  // One lock file per data path, out of the data folder's way; flock
  // serialises threads (each opens its own descriptor) and processes alike.
  std::string name = fs::path(path).lexically_relative(out_dir_).string();
  std::replace(name.begin(), name.end(), '/', '_');
  ensure_directory(out_dir_ + "/.locks");
  return std::make_unique<FileLock>(out_dir_ + "/.locks/" + name + ".lock");
}

void DataStore::log(const std::string& line) {
  std::lock_guard<std::mutex> lock(log_mutex_);
  log_ << line;
  log_.flush();
}

std::unique_ptr<DataPlan> make_data_plan(const tasks::Task& task, const algorithms::Algorithm& algorithm,
                                         const std::vector<int64_t>& demo_counts, uint64_t seed,
                                         int64_t learner_epochs, tasks::Draw draw) {
  if (algorithm.data == algorithms::DataSource::kOwnRounds) {
    if (!task.round_collection() || task.subject_recordings())
      throw UsageError("task " + task.name() + " cannot collect the rounds that '" + algorithm.name + "' needs");
    return std::make_unique<NestedPool>(task, &algorithm, demo_counts, seed, learner_epochs);
  }
  if (task.subject_recordings()) return std::make_unique<SubjectPools>(task, seed, draw);
  if (task.nested_demos()) return std::make_unique<NestedPool>(task, nullptr, demo_counts, seed, learner_epochs);
  return std::make_unique<FreshDemos>(task, seed);
}

}  // namespace stablebc::experiments
