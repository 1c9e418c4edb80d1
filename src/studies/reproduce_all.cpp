#include "stablebc/studies/reproduce_all.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <exception>
#include <filesystem>
#include <memory>
#include <ostream>
#include <vector>

#include "stablebc/common/duration.h"
#include "stablebc/common/error.h"
#include "stablebc/reports/paper_report.h"
#include "stablebc/reports/summary_report.h"
#include "stablebc/runner/experiment_folder.h"
#include "stablebc/runner/reproduce.h"
#include "stablebc/runner/run_costs.h"
#include "stablebc/runner/run_eta.h"
#include "stablebc/runner/run_grid.h"
#include "stablebc/runner/run_pool.h"
#include "stablebc/tasks/task.h"

namespace stablebc::experiments {
namespace fs = std::filesystem;

namespace {

struct Planned {
  const TaskGrid* grid = nullptr;
  std::unique_ptr<tasks::Task> task;
  ReproduceOptions options;         // what the task's reproduction is given
  std::unique_ptr<RunCosts> costs;  // the task's model corrected by the grid's finished runs
  size_t runs = 0, finished = 0;
  double estimate = 0;  // seconds of one core for the runs left
  // The data items the runs left need that no finished run used, and their
  // seconds of one core at what the folder's records say its items cost.
  size_t data_items = 0;
  double data_seconds = 0;
  bool data_priced = false;  // some item of the folder's cost a second or more
};

ReproduceOptions task_options(const TaskGrid& g, const AllOptions& o, int jobs) {
  ReproduceOptions r;
  r.demos = g.demos;
  r.reps = g.reps;
  r.algorithms = g.algorithms;
  r.jobs = jobs;
  r.seed = o.seed;
  r.epochs = o.epochs;
  r.rollouts = o.rollouts;
  r.out_dir = o.out_dir + "/" + g.task;
  return r;
}

// One task's plan. Its folder and finished records are checked as its
// reproduction will check them (a folder of these settings, records of its
// grid and whole): each one it would stop at goes to `refused`, so that all
// are named before anything runs rather than after the hours of the tasks
// before it.
Planned plan_task(const TaskGrid& g, const AllOptions& o, int jobs, std::vector<std::string>& refused) {
  Planned p;
  p.grid = &g;
  p.task = tasks::make_task(g.task);
  p.options = task_options(g, o, jobs);
  p.costs = std::make_unique<RunCosts>(*p.task);
  const RunGrid grid(*p.task, p.options);  // the settings resolved as the reproduction resolves them
  const ExperimentFolder folder(p.options.out_dir);
  bool claimable = true;  // else its records are counted, not read: the folder's refusal says it all
  try {
    folder.check_claim(g.task, grid.options());
  } catch (const InputError& e) {
    refused.push_back(e.what());
    claimable = false;
  }
  std::vector<RunRecord> records;
  std::vector<RunKey> left_keys;
  for (const auto& key : grid.runs()) {
    ++p.runs;
    if (!fs::exists(folder.record_path(key))) {
      left_keys.push_back(key);
      continue;
    }
    if (!claimable) {
      ++p.finished;
      continue;
    }
    try {
      records.push_back(folder.record(g.task, key, grid.options()));
      p.costs->measured(records.back());
      ++p.finished;
    } catch (const InputError& e) {
      refused.push_back(e.what());
    }
  }
  for (const auto& key : left_keys) p.estimate += p.costs->seconds(key);  // corrected by every finished run
  RunEta data(jobs);  // for its data items, as the pool's ETA will count them
  plan_eta(data, grid, *p.costs, records, left_keys);
  p.data_items = data.data_left();
  p.data_seconds = data.data_seconds_left();
  p.data_priced = data.data_priced();
  return p;
}

std::string plural(size_t n, const char* word) { return fmt::format("{} {}{}", n, word, n == 1 ? "" : "s"); }

}  // namespace

void reproduce_all(const Profile& profile, const AllOptions& o, std::ostream& log) {
  const int jobs = job_count(o.jobs);
  std::vector<Planned> plan;
  std::vector<std::string> refused;
  size_t total = 0, done_before = 0, data_items = 0, unpriced_items = 0;
  double left = 0, data_left = 0;
  for (const auto& g : profile.grids) {
    plan.push_back(plan_task(g, o, jobs, refused));
    const auto& p = plan.back();
    total += p.runs, done_before += p.finished, left += p.estimate;
    data_items += p.data_items, data_left += p.data_seconds;
    if (!p.data_priced) unpriced_items += p.data_items;
  }
  log << fmt::format("[all] profile {} ({}) into {}, {} parallel jobs:\n", profile.name, profile.description,
                     o.out_dir, jobs);
  for (const auto& p : plan) {
    std::string demos, algs;
    for (auto d : p.grid->demos) demos += fmt::format("{}{}", demos.empty() ? "" : ",", d);
    for (const auto& a : p.grid->algorithms) algs += (algs.empty() ? "" : ",") + a;
    std::string data;
    if (p.data_items > 0)
      data = fmt::format(", {} to make ({})", plural(p.data_items, "data item"),
                         p.data_priced ? "~" + format_duration(p.data_seconds) : "cost unknown: none made yet");
    log << fmt::format("  {:<13} demos {:<26} {:<30} x{:<3} {:>4} runs, {:>4} finished, ~{} of CPU left{}\n",
                       p.grid->task, demos, algs, p.grid->reps, p.runs, p.finished, format_duration(p.estimate),
                       data);
  }
  std::string data;
  if (data_items > unpriced_items)
    data = fmt::format("; their data another ~{} ({}, priced by the items these folders made{})",
                       format_duration(data_left / jobs), plural(data_items - unpriced_items, "item"),
                       unpriced_items ? fmt::format(", and {} not priced", unpriced_items) : "");
  else if (data_items > 0)
    data = fmt::format("; and {} not priced (their tasks have made none yet)", plural(data_items, "data item"));
  log << fmt::format("[all] {} runs, {} finished; estimated {} on {} cores (the tasks' run costs, corrected by "
                     "the finished runs' times){}\n",
                     total, done_before, format_duration(left / jobs), jobs, data);
  for (const auto& why : refused) log << "[all] refused: " << why << "\n";
  log.flush();
  if (!refused.empty())
    throw InputError(fmt::format("reproduce --all: {} {} above would stop the reproduction, the first: {}",
                                 refused.size(), refused.size() == 1 ? "folder or record" : "folders or records",
                                 refused.front()));
  if (o.plan_only) return;

  // The ETA over the whole profile: the running task's own, plus the later
  // tasks' estimates: those with finished runs of their own as corrected by
  // them (RunCosts), the others' model scaled by how this process's finished
  // runs compare with their estimates (how fast the machine is today), and
  // the data their folders price.
  const auto start = std::chrono::steady_clock::now();
  size_t done = done_before;
  double estimated_done = 0, run_seconds = 0;
  bool caller_stopped = false;
  std::exception_ptr first_failure, ended_by;
  std::vector<std::string> stopped_tasks;
  size_t tasks_begun = 0;
  for (size_t t = 0; t < plan.size(); ++t) {
    const auto& p = plan[t];
    double later_corrected = 0, later_modelled = 0;
    for (size_t u = t + 1; u < plan.size(); ++u) {
      (plan[u].finished ? later_corrected : later_modelled) += plan[u].estimate;
      later_corrected += plan[u].data_seconds;  // priced by its own folder's items, or 0
    }
    const auto& g = *p.grid;
    ReproduceOptions r = p.options;
    const auto& task = p.task;
    r.on_run = [&, later_corrected, later_modelled](const RunRecord& record, double task_seconds_left) {
      ++done;
      estimated_done += p.costs->seconds(record.key);
      run_seconds += record.train_eval_seconds();
      const double elapsed = seconds_since(start);
      const double scale = run_seconds > 0 && estimated_done > 0 ? run_seconds / estimated_done : 1.0;
      const double eta = task_seconds_left + (later_corrected + later_modelled * scale) / jobs;
      log << fmt::format("[all] {}/{} runs of profile {} | {} elapsed, eta {} for the whole profile\n", done,
                         total, profile.name, format_duration(elapsed), format_duration(eta));
      if (!o.on_run) return;
      try {
        o.on_run(done, total);
      } catch (...) {
        caller_stopped = true;  // a stop the caller asked for: no later task
        throw;
      }
    };
    if (!o.reference_dir.empty() && !task->info().paper_curve.empty())
      r.paper_curve = o.reference_dir + "/" + task->info().paper_curve;
    log << fmt::format("[all] task {}: {}\n", g.task, r.out_dir);
    ++tasks_begun;
    // A task whose runs failed (its pool went on past them, run_pool.h) keeps
    // its records and leaves the later tasks to run, unless failures in a
    // row stopped it (a cause beyond one run); the first failure is rethrown
    // after the report.
    try {
      reproduce_and_summarise(*task, r, log);  // the summary also of a task whose runs failed
    } catch (const std::exception& e) {
      if (caller_stopped) throw;
      if (!first_failure) first_failure = std::current_exception();
      stopped_tasks.push_back(g.task);
      const bool stopped = dynamic_cast<const GridStopped*>(&e) != nullptr;
      if (stopped) ended_by = std::current_exception();  // what the profile stops with, then
      const bool go_on = t + 1 < plan.size() && !stopped;
      log << fmt::format("[all] task {} stopped: {}{}\n", g.task, one_line_message(e),
                         go_on ? "; the later tasks go on" : "");
      log.flush();
      if (!go_on) break;
    }
  }
  if (stopped_tasks.empty()) {
    log << fmt::format("[all] profile {} finished: {} runs in {}; the summaries are in {}/<task>/summary.md\n",
                       profile.name, total, format_duration(seconds_since(start)), o.out_dir);
    write_report({o.out_dir, o.reference_dir}, log);
    return;
  }
  try {  // the report of what there is; its own failure (a full disk) must not hide the runs'
    write_report({o.out_dir, o.reference_dir}, log);
  } catch (const std::exception& e) {
    log << fmt::format("[all] the report could not be written: {}\n", one_line_message(e));
  }
  std::string names;
  for (const auto& n : stopped_tasks) names += (names.empty() ? "" : ", ") + n;
  log << fmt::format("[all] profile {}: {} of {} tasks stopped ({}){}; the same command goes on from their records "
                     "once the cause is fixed. {}:\n",
                     profile.name, stopped_tasks.size(), plan.size(), names,
                     tasks_begun < plan.size() ? fmt::format(", {} not begun", plan.size() - tasks_begun) : "",
                     ended_by ? "What stopped it" : "The first failure");
  log.flush();
  std::rethrow_exception(ended_by ? ended_by : first_failure);
}

}  // namespace stablebc::experiments
