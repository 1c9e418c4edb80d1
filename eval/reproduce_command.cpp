// `stablebc reproduce`: a paper experiment end to end, resumable, in parallel.
#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>
#include <sstream>

#include "src/cli/cli_support.h"
#include "src/cli/commands.h"
#include "stablebc/common/error.h"
#include "stablebc/experiments/reproduce.h"
#include "stablebc/tasks/task.h"

namespace stablebc::cli {
namespace {

struct ReproduceArgs {
  std::string task = "intersection";
  std::string demos;  // empty: the task's
  std::string algs;
  std::string out;
  std::string ccil_dynamics = "known";
  experiments::ReproduceOptions options;
};

void run_reproduce(ReproduceArgs a) {
  const auto task = tasks::make_task(a.task);
  auto& o = a.options;
  if (a.demos.empty()) o.demos = task->default_demos();
  else
    for (auto d : parse_int_list(a.demos, "--demos")) o.demos.push_back(d);
  if (!a.algs.empty()) {
    std::stringstream in(a.algs);
    std::string alg;
    while (std::getline(in, alg, ',')) o.algorithms.push_back(algorithms::with_ccil_dynamics(alg, a.ccil_dynamics));
  } else if (a.ccil_dynamics != "known") {
    for (const auto& alg : task->default_algorithms())
      o.algorithms.push_back(algorithms::with_ccil_dynamics(alg, a.ccil_dynamics));
  }
  o.out_dir = a.out.empty() ? "results/" + task->name() : a.out;
  if (o.paper_curve.empty() && task->name() == "intersection")
    o.paper_curve = reference_data_dir() + "/intersection_paper.csv";
  experiments::reproduce(*task, o, std::cout);
}

}  // namespace

void add_reproduce_command(CLI::App& app) {
  auto a = std::make_shared<ReproduceArgs>();
  a->options.demos.clear();
  auto* cmd = app.add_subcommand("reproduce", "Run a paper experiment: collect, train, evaluate, summarise");
  auto& o = a->options;
  cmd->add_option("--task", a->task, "Task")->check(CLI::IsMember(tasks::task_list()))->capture_default_str();
  cmd->add_option("--demos", a->demos, "Demonstration counts (default: the task's, e.g. 2,5,10,20)");
  cmd->add_option("--reps", o.reps, "Repetitions of the whole pipeline")->check(positive())->capture_default_str();
  cmd->add_option("--algs", a->algs, "Algorithms, comma separated (default: all of the task's)");
  cmd->add_option("--jobs", o.jobs, "Parallel runs, each on one thread (0: number of cores)")
      ->check(non_negative())->capture_default_str();
  cmd->add_option("--rollouts", o.rollouts, "Evaluation rollouts per test condition (default: the task's, "
                  "100; air_hockey 10)")->check(positive());
  cmd->add_option("--epochs", o.epochs, "Training epochs (0: the task's default)")
      ->check(non_negative())->capture_default_str();
  cmd->add_option("--seed", o.seed, "Base seed of every run")->check(seed_value())->capture_default_str();
  cmd->add_option("--ccil-dynamics", a->ccil_dynamics,
                  "CCIL's dynamics: known (the reference's augmentation) or learned (CCIL paper)")
      ->check(CLI::IsMember({"known", "learned"}))->capture_default_str();
  cmd->add_option("--paper-curve", o.paper_curve, "CSV of published values to draw dashed");
  cmd->add_option("--out", a->out, "Results folder (default: results/<task>)");
  cmd->callback([a] { run_reproduce(*a); });
}

}  // namespace stablebc::cli
