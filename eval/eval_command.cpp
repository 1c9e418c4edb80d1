// `stablebc eval`: a trained policy in one of the task's test conditions.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "models/torchscript_export.h"
#include "src/cli/cli_support.h"
#include "src/cli/commands.h"
#include "src/tasks/task.h"

namespace stablebc::cli {
namespace {

struct EvalArgs {
  std::string task = "intersection";
  std::string policy;
  tasks::EvalOptions eval;
  bool json = false;
};

void run_eval(const EvalArgs& a) {
  const auto task = tasks::make_task(a.task);
  models::ExportedPolicy policy(a.policy);
  const auto r = task->evaluate(policy, a.eval);
  if (a.json) {
    nlohmann::json j = {{"task", task->name()},   {"policy", a.policy},
                        {"algorithm", policy.info().algorithm},
                        {"test_case", r.test_case}, {"test_name", r.test_name},
                        {"rollouts", a.eval.rollouts}, {"seed", a.eval.seed},
                        {"metric", task->metric_name()}, {"mean", r.mean},
                        {"sem", r.sem},           {"scores", r.scores}};
    for (const auto& [key, value] : r.details) j["details"][key] = value;
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::cout << fmt::format("{} test {} ({}), {} rollouts: {} {:.3f} +- {:.3f} (mean +- SEM; {} is better)\n",
                           task->name(), r.test_case, r.test_name, r.scores.size(), task->metric_name(),
                           r.mean, r.sem, task->lower_is_better() ? "lower" : "higher");
  for (const auto& [key, value] : r.details) std::cout << fmt::format("  {}: {:.4g}\n", key, value);
  if (!a.eval.plot_path.empty()) std::cout << "wrote " << a.eval.plot_path << "\n";
}

}  // namespace

void add_eval_command(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  auto* cmd = app.add_subcommand("eval", "Evaluate an exported policy in a task's test condition");
  cmd->add_option("--task", a->task, "Task")->check(CLI::IsMember(tasks::task_list()))->capture_default_str();
  cmd->add_option("--policy", a->policy, "Exported policy (policy.pt)")->required();
  cmd->add_option("--test-case", a->eval.test_case, "Test condition (intersection: 1, 2, 3; quadrotor: 1)")
      ->capture_default_str();
  cmd->add_option("--rollouts", a->eval.rollouts, "Rollouts")->check(positive())->capture_default_str();
  cmd->add_option("--seed", a->eval.seed, "Seed of the starts and the human's draws")->capture_default_str();
  cmd->add_option("--plot", a->eval.plot_path, "Write a PNG of the first rollouts");
  cmd->add_option("--plotted", a->eval.plotted, "Rollouts drawn in the PNG")->check(positive())->capture_default_str();
  cmd->add_option("--action-noise", a->eval.action_noise,
                  "Quadrotor: test-time action noise, std as a fraction of (1, 0.4, 0.4) (default 0.1)")
      ->check(non_negative());
  cmd->add_flag("--json", a->json, "Print the result (and every rollout's score) as JSON");
  cmd->callback([a] { run_eval(*a); });
}

}  // namespace stablebc::cli
