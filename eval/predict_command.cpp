// `stablebc predict`: run an exported policy on every row of a dataset.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <torch/torch.h>

#include <filesystem>
#include <iostream>
#include <memory>

#include "stablebc/datasets/csv_format.h"
#include "stablebc/sources/data_source.h"
#include "stablebc/models/torchscript_export.h"
#include "src/cli/commands.h"
#include "src/cli/cli_support.h"
#include "stablebc/common/error.h"

namespace stablebc::cli {
namespace {

struct PredictArgs {
  DataFileArgs file;
  std::string policy, data, out = "predictions.csv";
};

// True when `a` and `b` name one existing file (through links or ./ too).
bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  return std::filesystem::equivalent(a, b, ec) && !ec;
}

void run_predict(const PredictArgs& a) {
  for (const auto& [flag, path] : {std::pair{"--data", a.data}, std::pair{"--policy", a.policy}})
    if (same_file(a.out, path))
      throw UsageError("--out " + a.out + " is the " + flag + " file; choose another output file");
  models::ExportedPolicy policy(a.policy);
  const auto& info = policy.info();
  auto data = load_data_file(data_source(a.data, a.file), datasets::states_for_policy(info.nx, info.ny)).data;
  torch::NoGradGuard no_grad;
  auto actions = policy.forward(data.state());
  const bool had_labels = data.nu() == info.nu;
  const double mse = had_labels ? torch::mse_loss(actions.to(torch::kFloat64), data.u).item<double>() : 0.0;
  data.u = actions.to(torch::kFloat64);
  datasets::save_csv(data, a.out);
  std::cout << fmt::format("wrote {} actions to {}", data.size(), a.out);
  if (had_labels) std::cout << fmt::format(" (MSE against the file's u columns: {:.6g})", mse);
  std::cout << "\n";
}

}  // namespace

void add_predict_command(CLI::App& app) {
  auto a = std::make_shared<PredictArgs>();
  auto* cmd = app.add_subcommand("predict", "The policy's action for every row of a dataset");
  cmd->add_option("--policy", a->policy, "Exported policy (policy.pt)")->required();
  cmd->add_option("--data", a->data, "Dataset file: CSV or HDF5 (u columns optional)")->required();
  add_data_file_options(*cmd, a->file);
  cmd->add_option("--out", a->out, "Output CSV: the rows with u replaced by the policy's action")
      ->check(output_path())
      ->capture_default_str();
  cmd->callback([a] { run_predict(*a); });
}

}  // namespace stablebc::cli
