// `stablebc export`: a trained policy.pt in another deployable form: ONNX
// (models/onnx/onnx_export.h), checked by onnx::checker, for ONNX Runtime and
// the robot stacks built on it; or the weights file of the LibTorch-free
// runtime (runtime/policy_runtime.h), which a control loop runs with Eigen
// alone and without heap allocation.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>

#include "src/cli/cli_support.h"
#include "src/cli/commands.h"
#include "stablebc/common/error.h"
#include "stablebc/models/runtime_export.h"
#include "stablebc/models/torchscript_export.h"
#include "stablebc/onnx/onnx_export.h"

namespace stablebc::cli {
namespace {

struct ExportArgs {
  std::string format, policy, out;
};

}  // namespace

const std::vector<std::string>& export_formats() {
  static const std::vector<std::string> formats = {"onnx", "runtime"};
  return formats;
}

void write_deployable(const std::string& policy_pt, const std::string& format, const std::string& out) {
  const models::ExportedPolicy policy(policy_pt);
  const auto& i = policy.info();
  std::string what;
  if (format == "onnx") {
    models::export_onnx(policy, out);
    what = fmt::format("ONNX opset {}, input state [batch, {}], output action [batch, {}]", models::kOnnxOpset,
                       i.nx + i.ny, i.nu);
  } else if (format == "runtime") {
    models::export_runtime(policy, out);
    what = "weights of stablebc::runtime";
  } else {
    throw UsageError("unknown export format '" + format + "' (onnx or runtime)");
  }
  std::cout << fmt::format("wrote {} ({}; {} policy of task {}: nx {}, ny {}, nu {}) from {}\n", out, what,
                           i.algorithm, i.task, i.nx, i.ny, i.nu, policy_pt);
}

void add_export_command(CLI::App& app) {
  auto a = std::make_shared<ExportArgs>();
  auto* cmd = app.add_subcommand("export", "Write a trained policy.pt in another deployable form");
  cmd->add_option("--format", a->format,
                  "onnx: an ONNX model (opset 13, batch dimension free) for ONNX Runtime; runtime: the weights "
                  "of the LibTorch-free, allocation-free runtime (stablebc::runtime). Default: from --out's "
                  "extension, .onnx or .sbcw")
      ->check(CLI::IsMember(export_formats()));
  cmd->add_option("policy", a->policy, "Exported policy (policy.pt)")->required();
  cmd->add_option("--out", a->out, "Output file (e.g. policy.onnx, policy.sbcw)")->check(output_path())->required();
  cmd->callback([a] {
    std::string format = a->format;
    if (format.empty()) {
      const auto ext = std::filesystem::path(a->out).extension().string();
      if (ext == ".onnx") format = "onnx";
      else if (ext == ".sbcw") format = "runtime";
      else throw UsageError("give --format onnx or runtime (or an --out ending in .onnx or .sbcw), not " + a->out);
    }
    write_deployable(a->policy, format, a->out);
  });
}

}  // namespace stablebc::cli
