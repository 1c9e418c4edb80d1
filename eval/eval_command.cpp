// `stablebc eval`: a trained policy in one of the task's test conditions.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "stablebc/models/runtime_export.h"
#include "stablebc/models/torchscript_export.h"
#include "stablebc/onnx/onnx_runtime.h"
#include "src/cli/cli_support.h"
#include "src/cli/commands.h"
#include "stablebc/common/error.h"
#include "stablebc/tasks/task.h"

namespace stablebc::cli {
namespace {

struct EvalArgs {
  std::string task = "intersection";
  std::string policy;
  tasks::EvalOptions eval;
  int64_t player = 0;
  bool expert = false;
  std::string runtime = "torchscript";
  bool json = false;
};

// The registered tasks that can do what `can` asks, for the usage errors ("arm and arm_acceleration").
std::string tasks_that(const std::function<bool(const tasks::Task&)>& can) {
  std::vector<std::string> names;
  for (const auto& name : tasks::task_list())
    if (can(*tasks::make_task(name))) names.push_back(name);
  std::string s;
  for (size_t i = 0; i < names.size(); ++i)
    s += (i == 0 ? "" : i + 1 == names.size() ? " and " : ", ") + names[i];
  return s;
}

void run_eval(const EvalArgs& a) {
  const auto task = tasks::make_task(a.task);
  if (!a.eval.video_path.empty() && !task->has_camera())
    throw UsageError("--video records a camera: task " + task->name() + " has none (" +
                     tasks_that([](const tasks::Task& t) { return t.has_camera(); }) + " have)");
  // Checked before the rollouts, so that a bad output path cannot throw the
  // evaluation away at its end.
  for (const std::string& out : {a.eval.plot_path, a.eval.video_path}) {
    std::error_code ec;
    if (!out.empty() && std::filesystem::is_directory(out, ec))
      throw UsageError(out + " is a directory; --plot and --video take a file name");
  }
  auto options = a.eval;
  if (options.rollouts <= 0) options.rollouts = task->default_rollouts();
  const auto* subjects = task->subject_recordings();
  const auto* expert = task->expert_evaluation();
  const auto with_players = [] {
    return tasks_that([](const tasks::Task& t) { return t.subject_recordings() != nullptr; });
  };
  const auto with_expert = [] {
    return tasks_that([](const tasks::Task& t) { return t.expert_evaluation() != nullptr; });
  };
  if (a.player > 0 && !subjects)
    throw UsageError("--player is for the tasks with simulated players: " + with_players() + " (task " +
                     task->name() + " has none)");
  if (a.expert && !expert)
    throw UsageError("--expert is for the tasks with a scripted expert to roll out: " + with_expert() + " (task " +
                     task->name() + " has none)");
  if ((a.player > 0) + a.expert + !a.policy.empty() > 1) throw UsageError("give one of --policy, --player and --expert");
  if (a.player == 0 && !a.expert && a.policy.empty())
    throw UsageError("--policy is required (or --player K for " + with_players() + ", --expert for " + with_expert() +
                     ")");
  std::unique_ptr<models::ExportedPolicy> policy;
  if ((a.player > 0 || a.expert) && a.runtime != "torchscript")
    throw UsageError("--runtime is for --policy, not --player or --expert");
  if (!a.policy.empty()) {
    policy = std::make_unique<models::ExportedPolicy>(a.policy);
    if (a.runtime == "runtime") policy->set_backend(models::runtime_backend(*policy));
    if (a.runtime == "onnx") policy->set_backend(models::onnx_backend(*policy));
  }
  const auto r = policy     ? task->evaluate(*policy, options)
                 : a.expert ? expert->evaluate_expert(options)
                            : subjects->evaluate_subject(a.player - 1, options);
  const std::string who = policy ? policy->info().algorithm : a.expert ? "expert" : fmt::format("player {}", a.player);
  if (a.json) {
    nlohmann::json j = {{"task", task->name()},
                        {"policy", a.policy.empty() ? nlohmann::json(nullptr) : nlohmann::json(a.policy)},
                        {"algorithm", who},
                        {"runtime", policy ? policy->backend_name() : a.expert ? "scripted expert" : "simulated player"},
                        {"test_case", r.test_case}, {"test_name", r.test_name},
                        {"rollouts", options.rollouts}, {"seed", a.eval.seed},
                        {"metric", task->test_metric(r.test_case)}, {"mean", r.mean},
                        {"sem", r.sem},           {"scores", r.scores}};
    for (const auto& [key, value] : r.details) j["details"][key] = value;
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::cout << fmt::format("{} test {} ({}), {} rollouts{}: {} {:.3f} +- {:.3f} (mean +- SEM; {} is better)\n",
                           task->name(), r.test_case, r.test_name, r.scores.size(),
                           policy ? " through " + policy->backend_name() : " of the " + who, task->test_metric(r.test_case),
                           r.mean, r.sem, task->test_lower_is_better(r.test_case) ? "lower" : "higher");
  for (const auto& [key, value] : r.details) std::cout << fmt::format("  {}: {:.4g}\n", key, value);
  if (!a.eval.plot_path.empty()) std::cout << "wrote " << a.eval.plot_path << "\n";
  if (!a.eval.video_path.empty()) std::cout << "wrote " << a.eval.video_path << " (the first rollout)\n";
}

}  // namespace

void add_eval_command(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  auto* cmd = app.add_subcommand("eval", "Evaluate an exported policy in a task's test condition");
  cmd->add_option("--task", a->task, "Task")->check(CLI::IsMember(tasks::task_list()))->capture_default_str();
  cmd->add_option("--policy", a->policy, "Exported policy (policy.pt)");
  cmd->add_option("--player", a->player, "Air hockey: evaluate simulated player K (1-10) instead of a policy")
      ->check(CLI::Range(1, 10));
  cmd->add_flag("--expert", a->expert,
                "Arm: roll out the scripted demonstrator (no noise, no style) instead of a policy, in the same "
                "test protocol");
  cmd->add_option("--test-case", a->eval.test_case,
                  "Test condition (intersection: 1, 2, 3; quadrotor, visual: 1; air_hockey: 1 hits, "
                  "2 direction changes, 3 hits from the demonstrations' launches; arm, arm_acceleration: 1 as trained, "
                  "2 unseen starts, 3 a push, 4 unseen goals and obstacles)")
      ->capture_default_str();
  a->eval.rollouts = 0;
  cmd->add_option("--rollouts", a->eval.rollouts, "Rollouts (default: the task's, 100; air_hockey 10)")
      ->check(positive());
  cmd->add_option("--video", a->eval.video_path, "Record the first rollout: air hockey, its camera to an AVI; arm, arm_acceleration, "
                  "MuJoCo's renderer to an AVI or, with .png, five moments of it in one picture")
      ->check(output_path());
  cmd->add_option("--seed", a->eval.seed, "Seed of the starts and the human's draws")->check(seed_value())->capture_default_str();
  cmd->add_option("--plot", a->eval.plot_path, "Write a PNG of the first rollouts")->check(output_path());
  cmd->add_option("--plotted", a->eval.plotted, "Rollouts drawn in the PNG")->check(positive())->capture_default_str();
  cmd->add_option("--action-noise", a->eval.action_noise,
                  "Test-time action noise: quadrotor, std as a fraction of (1, 0.4, 0.4) (default 0.1); arm, "
                  "arm_acceleration, std of every joint's command (policy or --expert; default 0)")
      ->check(non_negative());
  cmd->add_option("--runtime", a->runtime,
                  "What runs the policy: torchscript (LibTorch), runtime (stablebc::runtime, as a control loop "
                  "would) or onnx (the policy exported to ONNX, in ONNX Runtime)")
      ->check(CLI::IsMember({"torchscript", "runtime", "onnx"}))
      ->capture_default_str();
  cmd->add_flag("--json", a->json, "Print the result (and every rollout's score) as JSON");
  cmd->callback([a] { run_eval(*a); });
}

}  // namespace stablebc::cli
