// `stablebc demo`: a toy to try the tools on without any paper data: make a
// small reaching dataset, train BC and Stable-BC on it, print the loss curves
// and the local stability of both policies.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <torch/types.h>

#include <iostream>
#include <memory>

#include "stablebc/datasets/csv_format.h"
#include "stablebc/models/torchscript_export.h"
#include "src/cli/cli_support.h"
#include "src/cli/commands.h"
#include "stablebc/dynamics/dynamics.h"
#include "stablebc/training/demo_data.h"
#include "stablebc/training/stability_report.h"
#include "stablebc/training/train_run.h"

namespace stablebc::cli {
namespace {

struct DemoArgs {
  std::string out = "results/demo";
  int64_t episodes = 10;
  int64_t epochs = 500;
  uint64_t seed = 0;
};

void run_demo(const DemoArgs& a) {
  training::DemoDataOptions data_opt;
  data_opt.episodes = a.episodes;
  data_opt.seed = a.seed;
  const auto data = training::make_demo_data(data_opt);
  const std::string data_path = a.out + "/demos.csv";
  datasets::save_csv(data, data_path);
  std::cout << fmt::format("demo: {} demonstrations of a 2-D point reaching a goal ({} rows) -> {}\n",
                           a.episodes, data.size(), data_path);
  for (const std::string alg : {"bc", "stable_bc"}) {
    training::TrainRunConfig c;
    c.task = "demo";
    c.loss = training::parse_loss(alg);
    c.seed = a.seed;
    c.trainer.epochs = a.epochs;
    c.trainer.lr = 1e-3;
    c.trainer.log_every = a.epochs / 10 > 0 ? a.epochs / 10 : 1;
    c.out_dir = a.out + "/" + alg;
    std::cout << fmt::format("\n== {} ==\n", alg);
    const auto result = training::run_training(c, data, &std::cout);
    models::ExportedPolicy exported(result.policy_path);
    const loss::PolicyFn fn = [&exported](const torch::Tensor& s) { return exported.forward(s); };
    const auto dyn = dynamics::make_dynamics(c.dynamics, data.nx());
    std::cout << fmt::format("wrote {}; local stability on the demonstrations:\n", result.policy_path)
              << training::report_table(training::stability_report(fn, *dyn, data));
  }
}

}  // namespace

void add_demo_command(CLI::App& app) {
  auto a = std::make_shared<DemoArgs>();
  auto* cmd = app.add_subcommand("demo", "Train BC and Stable-BC on a small built-in dataset");
  cmd->add_option("--out", a->out, "Output folder")->check(output_path())->capture_default_str();
  cmd->add_option("--demos", a->episodes, "Demonstrations")->check(positive())->capture_default_str();
  cmd->add_option("--epochs", a->epochs, "Training epochs")->check(positive())->capture_default_str();
  cmd->add_option("--seed", a->seed, "Seed")->check(seed_value())->capture_default_str();
  cmd->callback([a] { run_demo(*a); });
}

}  // namespace stablebc::cli
