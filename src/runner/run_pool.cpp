#include "stablebc/runner/run_pool.h"

#include <fmt/format.h>
#include <torch/types.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <map>
#include <mutex>
#include <ostream>
#include <thread>

#include "stablebc/common/duration.h"
#include "stablebc/common/error.h"
#include "stablebc/runner/experiment_folder.h"
#include "stablebc/runner/grid_run.h"
#include "stablebc/runner/run_eta.h"

namespace stablebc::experiments {
namespace {

using Clock = std::chrono::steady_clock;

constexpr size_t kFailuresInARowToStop = 3;

// An exception's message for the log line of its run.
std::string what_of(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const std::bad_alloc&) {
    return "out of memory (an allocation failed)";
  } catch (const std::exception& err) {
    return one_line_message(err);
  } catch (...) {
    return "an exception that is not a std::exception";
  }
}

// The progress lines and the ETA of a pool, used under its mutex (Pool::mu_).
class Progress {
 public:
  Progress(const RunGrid& grid, const RunCosts& costs, const std::vector<RunKey>& todo,
           const std::vector<RunRecord>& finished, int jobs, std::ostream& log)
      : grid_(grid), costs_(costs), todo_(todo.size()), before_(finished.size()), eta_(jobs), log_(log) {
    // The ETA weighs the runs by their estimated cost (the cheap amounts go
    // first, so the time per run done so far would promise too much) and
    // counts apart the items still to make (RunGrid::shared_item).
    plan_eta(eta_, grid, costs, finished, todo);
  }

  void started() { ++running_; }
  // A run that failed; if its data was made (in `data_seconds`), that data is there for the others.
  void failed(const RunKey& key, bool data_made, double data_seconds) {
    --running_;
    if (data_made) eta_.data_present(grid_.shared_item(key), data_seconds);
    not_run(key);
  }
  // A run left that will not run.
  void not_run(const RunKey& key) {
    ++failed_;
    eta_.dropped(grid_.shared_item(key), estimate(key));
  }
  // One line per finished run; returns the grid's estimated seconds left.
  double finished(const RunKey& key, const RunRecord& record) {
    --running_;
    ++done_;
    const double seconds = record.train_eval_seconds();
    eta_.finished(grid_.shared_item(key), estimate(key), seconds, record.collect_seconds);
    std::string metrics;
    for (const auto& [test, m] : record.tests) metrics += fmt::format(" t{} {:.2f}", test, m.mean);
    const size_t data_left = eta_.data_left();
    const double left = eta_.seconds_left();
    log_ << fmt::format("[reproduce] {}/{} done, {}{} running, {} left | {} elapsed, eta {}{} | {} ({:.0f}s):{}\n",
                        before_ + done_, before_ + todo_, failed_ ? fmt::format("{} failed, ", failed_) : "",
                        running_, todo_ - done_ - failed_ - running_,
                        format_duration(seconds_since(start_)), format_duration(left),
                        data_left ? fmt::format(" ({} data item{} to make)", data_left, data_left == 1 ? "" : "s")
                                  : "",
                        key.id(), seconds, metrics);
    log_.flush();
    return left;
  }

 private:
  double estimate(const RunKey& key) const { return costs_.seconds(key); }

  const RunGrid& grid_;
  const RunCosts& costs_;
  const size_t todo_, before_;
  size_t done_ = 0, failed_ = 0, running_ = 0;
  RunEta eta_;
  std::ostream& log_;
  const Clock::time_point start_ = Clock::now();
};

// The pool's workers and what they share, guarded by `mu_` (which also
// serialises the log). One run's failure (a diverged loss, a checkpoint of
// another run) costs that run, not the night's others: the pool goes on, a
// run whose shared data failed to be made fails at once rather than making
// it again, and the first failure is rethrown at the end. Failures in a row
// with no run finishing between them say the cause is not one run's (a full
// disk, a broken build): the pool stops.
class Pool {
 public:
  Pool(const RunGrid& grid, const RunCosts& costs, const std::vector<RunKey>& todo, std::vector<RunRecord>& records,
       int jobs, std::ostream& log)
      : grid_(grid), todo_(todo), folder_(grid.options().out_dir), log_(log),
        store_(grid.options().out_dir, log, mu_, grid.options().shared_data),
        progress_(grid, costs, todo, records, jobs, log), records_(records) {}

  // Every worker's loop; an exception escaping a run's bookkeeping (or the
  // caller's on_run, which asks the pool to stop) stops the pool.
  void work() {
    torch::set_num_threads(1);  // one core per job: the runs are the parallelism
    try {
      while (run_next()) {
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu_);
      if (!stop_) stop_ = std::current_exception();
      stopping_ = true;
    }
  }

  // Rethrows what stopped the pool or the first failure; nothing if every run finished.
  void result() {
    if (stop_) std::rethrow_exception(stop_);
    if (!first_failure_) return;
    const size_t not_started = todo_.size() - std::min(todo_.size(), made_ + failures_);
    log_ << fmt::format("[reproduce] task {}: {} of {} runs failed{}, {} finished with their records saved; the "
                        "same command goes on from the records once the cause is fixed (the error at the end is "
                        "the first failure)\n",
                        grid_.task().name(), failures_, todo_.size(),
                        not_started ? fmt::format(", {} not started", not_started) : "", made_);
    log_.flush();
    if (stopped_early_)
      throw GridStopped(fmt::format("task {}: {} runs failed in a row, so its runs stopped; the first of them: {}",
                                    grid_.task().name(), kFailuresInARowToStop, what_of(streak_first_)));
    std::rethrow_exception(first_failure_);
  }

 private:
  // Runs the next run left; false once none is left or the pool stops.
  bool run_next() {
    const size_t i = next_++;
    if (i >= todo_.size()) return false;
    const RunKey& key = todo_[i];
    // A run's data is keyed by its shared item and amount: an item is shared
    // by several amounts (the quadrotor's expert pool), and an amount may fail
    // where another does not (air hockey's recordings may fall short of it).
    const std::string shared = grid_.shared_item(key);
    const std::string item = shared + "@" + std::to_string(key.amount);
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (stopping_) return false;
      if (const auto it = failed_data_.find(item); it != failed_data_.end()) {  // deterministic: it would again
        progress_.not_run(key);
        ++failures_;
        log_ << fmt::format("[reproduce] {} not run, no record saved: its data ({}) failed for {}\n", key.id(),
                            shared, it->second);
        log_.flush();
        return true;
      }
      progress_.started();
    }
    RunRecord record;
    std::exception_ptr failure;
    bool in_data = true;
    double data_seconds = 0;
    try {
      auto prepared = prepare_run(grid_, key, store_);
      in_data = false;
      data_seconds = prepared.seconds;
      record = execute_run(grid_, key, std::move(prepared));
      save_record(record, folder_.record_path(key));
    } catch (...) {
      failure = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mu_);
    if (failure) {
      failed(key, failure, in_data ? item : "", data_seconds);
      return true;
    }
    failures_in_a_row_ = 0;
    const double left = progress_.finished(key, record);
    records_.push_back(std::move(record));
    ++made_;
    if (const auto& on_run = grid_.options().on_run; on_run && !stop_) on_run(records_.back(), left);
    return true;
  }

  // Under mu_: a run that failed, in making its shared data `item` (else
  // ""; its data then made in `data_seconds`).
  void failed(const RunKey& key, const std::exception_ptr& failure, const std::string& item, double data_seconds) {
    progress_.failed(key, item.empty(), data_seconds);
    ++failures_;
    if (!first_failure_) first_failure_ = failure;
    const std::string why = what_of(failure);
    // Runs already under way when their shared data failed for another fail
    // the same way: one failure of the data, not one more in a row.
    const bool again = !item.empty() && failed_data_.count(item);
    if (!item.empty()) failed_data_.emplace(item, key.id() + ": " + why);
    log_ << fmt::format("[reproduce] {} failed, no record saved: {}\n", key.id(), why);
    if (again) {
      log_.flush();
      return;
    }
    if (failures_in_a_row_++ == 0) streak_first_ = failure;
    if (failures_in_a_row_ >= kFailuresInARowToStop && !stopping_) {
      stopping_ = stopped_early_ = true;
      log_ << fmt::format("[reproduce] {} runs failed in a row: stopping (the runs under way finish)\n",
                          failures_in_a_row_);
    }
    log_.flush();
  }

  const RunGrid& grid_;
  const std::vector<RunKey>& todo_;
  const ExperimentFolder folder_;
  std::ostream& log_;
  std::mutex mu_;
  DataStore store_;
  Progress progress_;
  std::atomic<size_t> next_{0};
  std::vector<RunRecord>& records_;  // the grid's records: those before, then each saved here
  size_t made_ = 0;                  // records saved here
  std::map<std::string, std::string> failed_data_;  // shared item@amount -> the run it failed for, and why
  std::exception_ptr first_failure_, streak_first_, stop_;  // the first failure, the first of those in a row; a stop
  size_t failures_ = 0, failures_in_a_row_ = 0;
  bool stopping_ = false, stopped_early_ = false;
};

}  // namespace

int job_count(int jobs) { return std::max(1, jobs > 0 ? jobs : static_cast<int>(std::thread::hardware_concurrency())); }

void plan_eta(RunEta& eta, const RunGrid& grid, const RunCosts& costs, const std::vector<RunRecord>& finished,
              const std::vector<RunKey>& left) {
  for (const auto& r : finished) eta.data_present(grid.shared_item(r.key), r.collect_seconds);
  for (const auto& key : left) {
    const std::string item = grid.shared_item(key);
    eta.planned(item, costs.seconds(key));
    // made by a run killed before its record (a file's presence, no reading)
    if (grid.shared_item_made(key)) eta.data_present(item);
  }
}

void run_pool(const RunGrid& grid, const RunCosts& costs, const std::vector<RunKey>& todo,
              std::vector<RunRecord>& records, std::ostream& log) {
  const auto& o = grid.options();
  const int jobs = job_count(o.jobs);
  log << fmt::format("[reproduce] task {}: {} runs ({} already finished, {} to do) in {}, {} parallel jobs\n",
                     grid.task().name(), todo.size() + records.size(), records.size(), todo.size(), o.out_dir,
                     jobs);
  log.flush();
  if (todo.empty()) return;
  Pool pool(grid, costs, todo, records, jobs, log);
  std::vector<std::thread> threads;
  for (int j = 0; j < std::min<int>(jobs, static_cast<int>(todo.size())); ++j)
    threads.emplace_back([&] { pool.work(); });
  for (auto& t : threads) t.join();
  pool.result();
}

void prepare_data(const RunGrid& grid, const std::vector<RunKey>& todo, std::ostream& log) {
  std::mutex log_mu;
  DataStore store(grid.options().out_dir, log, log_mu, grid.options().shared_data);
  torch::set_num_threads(1);
  for (const auto& key : todo) {
    const auto start = Clock::now();
    prepare_run(grid, key, store);
    log << fmt::format("[reproduce] data of {} ready ({:.0f}s)\n", key.id(), seconds_since(start));
  }
}

}  // namespace stablebc::experiments
