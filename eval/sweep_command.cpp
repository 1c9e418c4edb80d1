// `stablebc sweep`: a training setting (a loss weight, the stability
// criterion) swept through the experiment runner, with the metric drawn against it.
#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>
#include <vector>

#include "src/cli/cli_support.h"
#include "src/cli/commands.h"
#include "stablebc/common/error.h"
#include "stablebc/studies/sweep.h"
#include "stablebc/tasks/task.h"

namespace stablebc::cli {
namespace {

struct SweepArgs {
  std::string task = "intersection", param, demos, out, subject_draw = "with_replacement";
  std::vector<std::string> set;
  bool no_baseline = false;
  experiments::SweepOptions options;
};

void run_sweep(SweepArgs a) {
  auto& o = a.options;
  const auto task = tasks::make_task(a.task);
  o.parameter = experiments::parse_sweep_parameter(a.param);
  o.base.demos.clear();
  if (a.demos.empty()) o.base.demos = {task->default_demos().front()};
  else
    for (auto d : parse_int_list(a.demos, "--demos")) o.base.demos.push_back(d);
  if (!a.set.empty()) o.base.training = set_assignments(a.set);
  o.base.subject_draw = tasks::parse_draw(a.subject_draw);
  if (a.no_baseline) o.baseline.clear();
  o.base.out_dir = a.out.empty() ? "results/sweep_" + task->name() + "_" + o.parameter.key : a.out;
  experiments::sweep(*task, o, std::cout);
}

}  // namespace

void add_sweep_command(CLI::App& app) {
  auto a = std::make_shared<SweepArgs>();
  auto* cmd = app.add_subcommand("sweep", "Sweep a training setting through the runner and draw the metric against it");
  auto& o = a->options;
  cmd->add_option("--task", a->task, "Task")->check(CLI::IsMember(tasks::task_list()))->capture_default_str();
  cmd->add_option("--param", a->param,
                  "KEY=V1,V2,...: a key of a run's config.json (lambda1 and lambda2 stand for lambda1_a2 and "
                  "lambda2_eig), e.g. lambda2=0,0.1,1,10,100")
      ->required();
  cmd->add_option("--alg", o.algorithm, "Algorithm whose setting is swept")->capture_default_str();
  cmd->add_option("--demos", a->demos, "Demonstration counts (default: the task's smallest)");
  cmd->add_option("--reps", o.base.reps, "Repetitions per value")->check(positive())->capture_default_str();
  cmd->add_option("--jobs", o.base.jobs, "Parallel runs, each on one thread (0: number of cores)")
      ->check(non_negative())->capture_default_str();
  cmd->add_option("--rollouts", o.base.rollouts, "Evaluation rollouts per test condition (default: the task's)")
      ->check(positive());
  cmd->add_option("--epochs", o.base.epochs, "Training epochs (0: the task's default)")
      ->check(non_negative())->capture_default_str();
  cmd->add_option("--seed", o.base.seed, "Base seed of every run")->check(seed_value())->capture_default_str();
  cmd->add_option("--set", a->set, "Another training setting for every run, KEY=VALUE; repeatable");
  cmd->add_option("--subject-draw", a->subject_draw, "Tasks with subjects: with_replacement or without_replacement")
      ->check(CLI::IsMember({"with_replacement", "without_replacement"}))->capture_default_str();
  cmd->add_option("--data-from", o.base.shared_data,
                  "A results folder of this task and seed whose data files every point reuses (default: the "
                  "first point's)");
  cmd->add_option("--baseline", o.baseline, "Algorithm trained once for comparison")->capture_default_str();
  cmd->add_flag("--no-baseline", a->no_baseline, "Train no baseline");
  cmd->add_option("--out", a->out, "Sweep folder (default: results/sweep_<task>_<key>)")->check(output_path());
  cmd->callback([a] { run_sweep(*a); });
}

}  // namespace stablebc::cli
