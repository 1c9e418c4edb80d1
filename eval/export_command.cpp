// `stablebc export`: a trained policy.pt in another deployable form. For now
// the weights file of the LibTorch-free runtime (runtime/policy_runtime.h),
// which a control loop runs with Eigen alone and without heap allocation.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "src/cli/cli_support.h"
#include "src/cli/commands.h"
#include "stablebc/models/runtime_export.h"
#include "stablebc/models/torchscript_export.h"

namespace stablebc::cli {
namespace {

struct ExportArgs {
  std::string format = "runtime", policy, out;
};

}  // namespace

void add_export_command(CLI::App& app) {
  auto a = std::make_shared<ExportArgs>();
  auto* cmd = app.add_subcommand("export", "Write a trained policy.pt in another deployable form");
  cmd->add_option("--format", a->format,
                  "runtime: the weights of the LibTorch-free, allocation-free runtime (stablebc::runtime)")
      ->check(CLI::IsMember({"runtime"}))
      ->capture_default_str();
  cmd->add_option("policy", a->policy, "Exported policy (policy.pt)")->required();
  cmd->add_option("--out", a->out, "Output file (e.g. policy.sbcw)")->check(output_path())->required();
  cmd->callback([a] {
    const models::ExportedPolicy policy(a->policy);
    models::export_runtime(policy, a->out);
    const auto& i = policy.info();
    std::cout << fmt::format("wrote {} ({} policy of task {}: nx {}, ny {}, nu {}) from {}\n", a->out, i.algorithm,
                             i.task, i.nx, i.ny, i.nu, a->policy);
  });
}

}  // namespace stablebc::cli
