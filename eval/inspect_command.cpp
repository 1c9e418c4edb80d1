// `stablebc inspect`: local stability of an exported policy on a dataset: how
// many rows have a stable A1 (continuous and discrete criteria), and the spread
// of max Re eig(A1), the one-step spectral radius and ||A2||. With --results:
// every recorded run of a results folder, into its stability.csv.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <torch/types.h>

#include <algorithm>
#include <iostream>
#include <memory>

#include "stablebc/datasets/csv_format.h"
#include "stablebc/sources/data_source.h"
#include "stablebc/models/torchscript_export.h"
#include "src/cli/cli_support.h"
#include "src/cli/commands.h"
#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/dynamics/dynamics.h"
#include "stablebc/reports/results_folder.h"
#include "stablebc/studies/stability_survey.h"
#include "stablebc/tasks/task.h"
#include "stablebc/training/stability_report.h"

namespace stablebc::cli {
namespace {

struct InspectArgs {
  DataFileArgs file;
  std::string policy, data, dynamics, json, results;
  double dt = 0;  // 0: the policy's task's control step (1 without a task)
};

void run_inspect(const InspectArgs& a) {
  if (!a.results.empty()) {
    if (!a.policy.empty() || !a.data.empty() || !a.json.empty() || !a.dynamics.empty() || a.dt > 0)
      throw UsageError("inspect: --results takes no --policy, --data, --dynamics, --dt or --json");
    for (const auto& folder : experiments::task_folders(a.results)) experiments::survey_stability(folder, std::cout);
    return;
  }
  if (a.policy.empty() || a.data.empty()) throw UsageError("inspect: needs --policy and --data (or --results DIR)");
  models::ExportedPolicy policy(a.policy);
  const auto& info = policy.info();
  const auto data = load_data_file(data_source(a.data, a.file), datasets::states_for_policy(info.nx, info.ny)).data;
  const auto dyn = dynamics::make_dynamics(a.dynamics.empty() ? info.dynamics : a.dynamics, info.nx);
  const loss::PolicyFn fn = [&policy](const torch::Tensor& s) { return policy.forward(s); };
  double dt = a.dt;
  if (dt <= 0) {
    const auto tasks = tasks::task_list();
    dt = std::find(tasks.begin(), tasks.end(), info.task) != tasks.end()
             ? tasks::make_task(info.task)->train_defaults().trainer.loss.eigen.dt
             : 1.0;
  }
  const auto report = training::stability_report(fn, *dyn, data, dt);
  if (a.json == "-") {
    std::cout << training::report_json(report);
    return;
  }
  std::cout << fmt::format("policy {} ({}, dynamics {}) on {}\n", a.policy, info.algorithm,
                           dyn->name(), a.data)
            << training::report_table(report);
  if (!a.json.empty()) {
    write_text_atomically(a.json, training::report_json(report));
    std::cout << "wrote " << a.json << "\n";
  }
}

}  // namespace

void add_inspect_command(CLI::App& app) {
  auto a = std::make_shared<InspectArgs>();
  auto* cmd = app.add_subcommand("inspect", "Local stability of a policy on a dataset");
  cmd->add_option("--policy", a->policy, "Exported policy (policy.pt)");
  cmd->add_option("--data", a->data, "Dataset file: CSV or HDF5 (u columns optional)");
  add_data_file_options(*cmd, a->file);
  cmd->add_option("--dynamics", a->dynamics, "Robot dynamics (default: the policy's)")
      ->check(CLI::IsMember({"single_integrator", "quadrotor"}));
  cmd->add_option("--dt", a->dt, "Control step of the discrete criterion (default: the policy's task's, else 1)")
      ->check(positive());
  cmd->add_option("--json", a->json, "Also write the report as JSON to this file ('-': stdout only)")
      ->check(output_path());
  cmd->add_option("--results", a->results,
                  "Instead: every recorded run of this results folder (a task's, or a folder of task folders) whose "
                  "policy is here, on its repetition's BC demonstrations, into <task folder>/stability.csv; "
                  "`report` shows it")
      ->check(output_path());
  cmd->callback([a] { run_inspect(*a); });
}

}  // namespace stablebc::cli
