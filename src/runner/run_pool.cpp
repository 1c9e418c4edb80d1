#include "stablebc/runner/run_pool.h"

#include <fmt/format.h>
#include <torch/types.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <ostream>
#include <thread>

#include "stablebc/common/duration.h"
#include "stablebc/runner/experiment_folder.h"
#include "stablebc/runner/grid_run.h"
#include "stablebc/runner/run_eta.h"

namespace stablebc::experiments {
namespace {

using Clock = std::chrono::steady_clock;

int job_count(const ReproduceOptions& o) {
  return std::max(1, o.jobs > 0 ? o.jobs : static_cast<int>(std::thread::hardware_concurrency()));
}

// The pool's shared state, guarded by `mu` (which also serialises the log).
class Progress {
 public:
  Progress(const RunGrid& grid, const std::vector<RunKey>& todo, const std::vector<RunRecord>& finished, int jobs,
           std::ostream& log)
      : grid_(grid), todo_(todo.size()), before_(finished.size()), eta_(jobs), log_(log) {
    // The ETA weighs the runs by their estimated cost (the cheap amounts go
    // first, so the time per run done so far would promise too much) and
    // counts apart the items still to make (RunGrid::shared_item).
    for (const auto& r : finished) eta_.data_present(grid.shared_item(r.key));
    for (const auto& key : todo) eta_.planned(grid.shared_item(key), estimate(key));
  }

  void started() { ++running_; }
  void failed() { --running_; }
  // One line per finished run; returns the grid's estimated seconds left.
  double finished(const RunKey& key, const RunRecord& record) {
    --running_;
    ++done_;
    const double seconds = record.train_seconds + record.eval_seconds;
    eta_.finished(grid_.shared_item(key), estimate(key), seconds, record.collect_seconds);
    std::string metrics;
    for (const auto& [test, m] : record.tests) metrics += fmt::format(" t{} {:.2f}", test, m.mean);
    const size_t data_left = eta_.data_left();
    const double left = eta_.seconds_left();
    log_ << fmt::format("[reproduce] {}/{} done, {} running, {} left | {} elapsed, eta {}{} | {} ({:.0f}s):{}\n",
                        before_ + done_, before_ + todo_, running_, todo_ - done_ - running_,
                        format_duration(seconds_since(start_)), format_duration(left),
                        data_left ? fmt::format(" ({} data item{} to make)", data_left, data_left == 1 ? "" : "s")
                                  : "",
                        key.id(), seconds, metrics);
    log_.flush();
    return left;
  }

 private:
  double estimate(const RunKey& key) const {
    return grid_.task().estimated_run_seconds(key.algorithm, key.amount);
  }

  const RunGrid& grid_;
  const size_t todo_, before_;
  size_t done_ = 0, running_ = 0;
  RunEta eta_;
  std::ostream& log_;
  const Clock::time_point start_ = Clock::now();
};

}  // namespace

std::vector<RunRecord> run_pool(const RunGrid& grid, const std::vector<RunKey>& todo,
                                const std::vector<RunRecord>& finished, std::ostream& log) {
  const auto& o = grid.options();
  const ExperimentFolder folder(o.out_dir);
  const int jobs = job_count(o);
  log << fmt::format("[reproduce] task {}: {} runs ({} already finished, {} to do) in {}, {} parallel jobs\n",
                     grid.task().name(), todo.size() + finished.size(), finished.size(), todo.size(), o.out_dir,
                     jobs);
  log.flush();
  std::mutex mu;
  DataStore store(o.out_dir, log, mu, o.shared_data);
  Progress progress(grid, todo, finished, jobs, log);
  std::vector<RunRecord> made;
  std::atomic<size_t> next{0};
  std::exception_ptr failure;
  auto worker = [&] {
    torch::set_num_threads(1);  // one core per job: the runs are the parallelism
    while (true) {
      const size_t i = next++;
      {
        std::lock_guard<std::mutex> lock(mu);
        if (failure || i >= todo.size()) return;
        progress.started();
      }
      try {
        auto record = execute_run(grid, todo[i], store);
        save_record(record, folder.record_path(todo[i]));
        std::lock_guard<std::mutex> lock(mu);
        const double left = progress.finished(todo[i], record);
        if (o.on_run) o.on_run(record, left);
        made.push_back(std::move(record));
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        progress.failed();
        if (!failure) failure = std::current_exception();
        return;
      }
    }
  };
  std::vector<std::thread> threads;
  for (int j = 0; j < std::min<int>(jobs, static_cast<int>(std::max<size_t>(todo.size(), 1))); ++j)
    threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);
  return made;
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
