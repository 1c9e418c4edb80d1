#include "stablebc/studies/reproduce_all.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <ostream>
#include <thread>
#include <vector>

#include "stablebc/common/duration.h"
#include "stablebc/reports/paper_report.h"
#include "stablebc/reports/summary_report.h"
#include "stablebc/runner/experiment_folder.h"
#include "stablebc/runner/reproduce.h"
#include "stablebc/tasks/task.h"

namespace stablebc::experiments {
namespace fs = std::filesystem;

namespace {

struct Planned {
  const TaskGrid* grid;
  size_t runs = 0, finished = 0;
  double estimate = 0;  // seconds of one core for the runs left
};

bool finished(const std::string& out, const std::string& alg, int64_t demos, int64_t rep) {
  return fs::exists(ExperimentFolder(out).record_path(RunKey{alg, demos, rep}));
}

}  // namespace

void reproduce_all(const Profile& profile, const AllOptions& o, std::ostream& log) {
  const int jobs = std::max(1, o.jobs > 0 ? o.jobs : static_cast<int>(std::thread::hardware_concurrency()));
  std::vector<Planned> plan;
  size_t total = 0, done_before = 0;
  double left = 0;
  for (const auto& g : profile.grids) {
    Planned p{&g};
    const auto task = tasks::make_task(g.task);
    const std::string out = o.out_dir + "/" + g.task;
    for (int64_t demos : g.demos)
      for (int64_t rep = 0; rep < g.reps; ++rep)
        for (const auto& alg : g.algorithms) {
          ++p.runs;
          if (finished(out, alg, demos, rep)) ++p.finished;
          else p.estimate += task->estimated_run_seconds(alg, demos);
        }
    total += p.runs, done_before += p.finished, left += p.estimate;
    plan.push_back(p);
  }
  log << fmt::format("[all] profile {} ({}) into {}, {} parallel jobs:\n", profile.name, profile.description,
                     o.out_dir, jobs);
  for (const auto& p : plan) {
    std::string demos, algs;
    for (auto d : p.grid->demos) demos += fmt::format("{}{}", demos.empty() ? "" : ",", d);
    for (const auto& a : p.grid->algorithms) algs += (algs.empty() ? "" : ",") + a;
    log << fmt::format("  {:<13} demos {:<26} {:<30} x{:<3} {:>4} runs, {:>4} finished, ~{} of CPU left\n",
                       p.grid->task, demos, algs, p.grid->reps, p.runs, p.finished, format_duration(p.estimate));
  }
  log << fmt::format("[all] {} runs, {} finished; estimated {} on {} cores (from the tasks' run costs, "
                     "measured on a 2-core machine)\n",
                     total, done_before, format_duration(left / jobs), jobs);
  log.flush();
  if (o.plan_only) return;

  // The ETA over the whole profile: the running task's own, plus the later
  // tasks' estimates scaled by how the finished runs' estimates compare with
  // the time they took to train and evaluate.
  const auto start = std::chrono::steady_clock::now();
  size_t done = done_before;
  double estimated_done = 0, run_seconds = 0;
  for (size_t t = 0; t < plan.size(); ++t) {
    const auto& p = plan[t];
    double later = 0;
    for (size_t u = t + 1; u < plan.size(); ++u) later += plan[u].estimate;
    const auto& g = *p.grid;
    ReproduceOptions r;
    r.demos = g.demos;
    r.reps = g.reps;
    r.algorithms = g.algorithms;
    r.jobs = jobs;
    r.seed = o.seed;
    r.epochs = o.epochs;
    r.rollouts = o.rollouts;
    r.out_dir = o.out_dir + "/" + g.task;
    const auto task = tasks::make_task(g.task);
    r.on_run = [&, later](const RunRecord& record, double task_seconds_left) {
      ++done;
      estimated_done += task->estimated_run_seconds(record.key.algorithm, record.key.amount);
      run_seconds += record.train_seconds + record.eval_seconds;
      const double elapsed = seconds_since(start);
      const double eta = task_seconds_left + (run_seconds > 0 ? later * run_seconds / estimated_done : later) / jobs;
      log << fmt::format("[all] {}/{} runs of profile {} | {} elapsed, eta {} for the whole profile\n", done,
                         total, profile.name, format_duration(elapsed), format_duration(eta));
      if (o.on_run) o.on_run(done, total);
    };
    if (!o.reference_dir.empty() && !task->info().paper_curve.empty())
      r.paper_curve = o.reference_dir + "/" + task->info().paper_curve;
    log << fmt::format("[all] task {}: {}\n", g.task, r.out_dir);
    write_summary(*task, r.out_dir, reproduce(*task, r, log), r.paper_curve, log);
  }
  log << fmt::format("[all] profile {} finished: {} runs in {}; the summaries are in {}/<task>/summary.md\n",
                     profile.name, total, format_duration(seconds_since(start)), o.out_dir);
  write_report({o.out_dir, o.reference_dir}, log);
}

}  // namespace stablebc::experiments
