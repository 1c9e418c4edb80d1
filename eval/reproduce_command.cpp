// `stablebc reproduce`: a paper experiment end to end, resumable, in parallel.
#include <CLI/CLI.hpp>

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "src/cli/cli_support.h"
#include "src/cli/commands.h"
#include "stablebc/algorithms/algorithm.h"
#include "stablebc/common/atomic_file.h"
#include "stablebc/common/duration.h"
#include "stablebc/common/error.h"
#include "stablebc/runner/profile.h"
#include "stablebc/studies/reproduce_all.h"
#include "stablebc/runner/reproduce.h"
#include "stablebc/reports/summary_report.h"
#include "stablebc/tasks/task.h"

namespace stablebc::cli {
namespace {

struct ReproduceArgs {
  std::string task = "intersection", config;
  std::map<std::string, CLI::Option*> flags;  // to tell given flags from defaults
  bool given(const std::string& name) const { return flags.at(name)->count() > 0; }
  std::string demos;  // empty: the task's
  std::string algs;
  std::string out;
  std::string ccil_dynamics = "known";
  std::vector<std::string> set;  // --set KEY=VALUE
  bool all = false, plan = false;
  std::string profile = "quick";
  std::string subject_draw = tasks::to_string(experiments::ReproduceOptions{}.subject_draw);
  experiments::ReproduceOptions options;
};

std::vector<std::string> profile_names() {
  std::vector<std::string> names;
  for (const auto& p : experiments::profiles()) names.push_back(p.name);
  return names;
}

// --all: every task's grid of a profile.
void run_all(const ReproduceArgs& a) {
  for (const char* flag : {"--task", "--reps"})
    if (a.given(flag)) throw UsageError(std::string("--all runs the profile's grids; ") + flag + " does not apply");
  if (!a.config.empty() || !a.demos.empty() || !a.algs.empty() || !a.set.empty() || !a.options.only.empty() ||
      !a.options.emit_jobs.empty())
    throw UsageError("--all runs the profile's grids; --config, --demos, --algs, --set, --only and --emit-jobs "
                     "are for one task");
  experiments::AllOptions o;
  // The paper's profiles share results/paper (quick is a subset of paper's runs); others have their own.
  o.out_dir = !a.out.empty() ? a.out : a.profile == "quick" ? "results/paper" : "results/" + a.profile;
  o.jobs = a.options.jobs;
  o.seed = a.options.seed;
  o.plan_only = a.plan;
  o.epochs = a.options.epochs;
  o.rollouts = a.options.rollouts;
  o.reference_dir = reference_data_dir();
  experiments::reproduce_all(experiments::find_profile(a.profile), o, std::cout);
}

void run_reproduce(ReproduceArgs a) {
  if (a.all) return run_all(a);
  if (a.given("--profile") || a.plan) throw UsageError("--profile and --plan go with --all");
  // Settings in layers: the defaults, then --config (an experiment.json), then the flags given.
  experiments::ReproduceOptions o = experiments::ReproduceOptions{};
  o.demos.clear();
  std::string task_name = a.task;
  if (!a.config.empty()) {
    const auto named = experiments::apply_reproduce_settings(o, read_text_file(a.config), a.config);
    if (!named.empty()) {
      if (a.given("--task") && named != a.task)
        throw UsageError(fmt::format("--task {} contradicts {}, which is for task '{}'", a.task, a.config, named));
      task_name = named;
    }
  }
  auto use = [&](const char* flag) { return a.config.empty() || a.given(flag); };
  if (use("--reps")) o.reps = a.options.reps;
  if (use("--rollouts")) o.rollouts = a.options.rollouts;
  if (use("--epochs")) o.epochs = a.options.epochs;
  if (use("--seed")) o.seed = a.options.seed;
  if (!a.set.empty()) o.training = set_assignments(a.set, o.training);
  if (use("--subject-draw")) o.subject_draw = tasks::parse_draw(a.subject_draw);
  o.jobs = a.options.jobs;
  o.shared_data = a.options.shared_data;
  o.only = a.options.only;
  o.data_only = a.options.data_only;
  o.emit_jobs = a.options.emit_jobs;
  o.max_array_size = a.options.max_array_size;
  std::error_code no_proc;  // the job lists call this very binary
  const auto self = std::filesystem::read_symlink("/proc/self/exe", no_proc);
  if (!no_proc) o.executable = self.string();
  o.paper_curve = a.options.paper_curve;
  const auto task = tasks::make_task(task_name);
  if (!a.demos.empty()) {
    o.demos.clear();
    for (auto d : parse_int_list(a.demos, "--demos")) o.demos.push_back(d);
  } else if (o.demos.empty()) {
    o.demos = task->default_demos();
  }
  if (!a.algs.empty()) {
    o.algorithms.clear();
    std::stringstream in(a.algs);
    std::string alg;
    while (std::getline(in, alg, ',')) o.algorithms.push_back(algorithms::with_ccil_dynamics(alg, a.ccil_dynamics));
  } else if (a.ccil_dynamics != "known") {
    if (o.algorithms.empty()) o.algorithms = task->default_algorithms();
    auto named = o.algorithms;
    o.algorithms.clear();
    for (const auto& alg : named)
      o.algorithms.push_back(algorithms::with_ccil_dynamics(alg, a.ccil_dynamics));
  }
  o.out_dir = a.out.empty() ? "results/" + task->name() : a.out;
  if (o.paper_curve.empty() && !task->info().paper_curve.empty())
    o.paper_curve = reference_data_dir() + "/" + task->info().paper_curve;
  const auto start = std::chrono::steady_clock::now();
  // One job of a job list, its job lists or its data alone: the summary is the gathering run's.
  experiments::reproduce_and_summarise(*task, o, std::cout);
  if (!o.only.empty() || !o.emit_jobs.empty() || o.data_only) return;
  std::cout << fmt::format("[reproduce] finished in {}\n", format_duration(seconds_since(start)));
}

}  // namespace

void add_reproduce_command(CLI::App& app) {
  auto a = std::make_shared<ReproduceArgs>();
  a->options.demos.clear();
  auto* cmd = app.add_subcommand("reproduce", "Run a paper experiment: collect, train, evaluate, summarise");
  auto& o = a->options;
  auto& f = a->flags;
  f["--task"] = cmd->add_option("--task", a->task, "Task")->check(CLI::IsMember(tasks::task_list()))->capture_default_str();
  cmd->add_option("--config", a->config,
                  "Settings as JSON (a results folder's experiment.json); flags given here override them");
  cmd->add_option("--demos", a->demos, "Demonstration counts (default: the task's, e.g. 2,5,10,20)");
  f["--reps"] = cmd->add_option("--reps", o.reps, "Repetitions of the whole pipeline")->check(positive())->capture_default_str();
  cmd->add_option("--algs", a->algs, "Algorithms, comma separated (default: the task's comparison in the paper)");
  f["--jobs"] = cmd->add_option("--jobs", o.jobs, "Parallel runs, each on one thread (0: number of cores)")
      ->check(non_negative())->capture_default_str();
  f["--rollouts"] = cmd->add_option("--rollouts", o.rollouts, "Evaluation rollouts per test condition (default: the task's, "
                  "100; air_hockey 10)")->check(positive());
  f["--epochs"] = cmd->add_option("--epochs", o.epochs, "Training epochs (0: the task's default)")
      ->check(non_negative())->capture_default_str();
  f["--seed"] = cmd->add_option("--seed", o.seed, "Base seed of every run")->check(seed_value())->capture_default_str();
  cmd->add_option("--ccil-dynamics", a->ccil_dynamics,
                  "CCIL's dynamics: known (the reference's augmentation) or learned (CCIL paper)")
      ->check(CLI::IsMember({"known", "learned"}))->capture_default_str();
  cmd->add_option("--set", a->set,
                  "A training setting for every run, KEY=VALUE with the keys of a run's config.json "
                  "(e.g. lambda1_a2=1, hidden=128,128, stability=discrete); repeatable");
  f["--subject-draw"] = cmd->add_option("--subject-draw", a->subject_draw,
                                        "Tasks with subjects (air_hockey): rows drawn with_replacement (the "
                                        "reference) or without_replacement")
                            ->check(CLI::IsMember({"with_replacement", "without_replacement"}))
                            ->capture_default_str();
  cmd->add_flag("--all", a->all,
                "Every task's grid of --profile, into --out/<task> (default out: results/paper for quick and paper, "
                "else results/<profile>)");
  f["--profile"] = cmd->add_option("--profile", a->profile,
                                   "With --all: quick (a subset of the paper's runs, ~30 min on 2 cores), paper "
                                   "(the full grid) or arm (the project's arm task beyond the paper, both modes)")
                       ->check(CLI::IsMember(profile_names()))->capture_default_str();
  cmd->add_flag("--plan", a->plan,
                "With --all: print the planned runs, the time estimate and the data to make, and name every folder "
                "and finished record the reproduction would refuse (exit code 1 if any); run nothing");
  cmd->add_option("--only", o.only,
                  "Only these runs of the grid, e.g. stable_bc/demos5_rep3 (a run record's command); no summary")
      ->delimiter(',');
  cmd->add_flag("--data-only", o.data_only, "With --only: collect and prepare those runs' data, train nothing");
  cmd->add_option("--emit-jobs", o.emit_jobs,
                  "Write the runs left as job lists into this folder (jobs.txt and data.txt for GNU parallel, "
                  "slurm.sbatch, data.sbatch and submit.sh for Slurm) instead of running them")
      ->check(output_path());
  cmd->add_option("--max-array-size", o.max_array_size,
                  "With --emit-jobs: the cluster's Slurm MaxArraySize; larger job lists become several arrays")
      ->check(CLI::Range(int64_t{2}, int64_t{100000000}))
      ->capture_default_str();
  cmd->add_option("--data-from", o.shared_data,
                  "Another results folder of this task and seed whose data files are reused (linked) instead of "
                  "collected again");
  cmd->add_option("--paper-curve", o.paper_curve, "CSV of published values to draw dashed");
  cmd->add_option("--out", a->out, "Results folder (default: results/<task>)")->check(output_path());
  cmd->callback([a] { run_reproduce(*a); });
}

}  // namespace stablebc::cli
