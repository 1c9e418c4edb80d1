// The ONNX export in a real ONNX runtime (ONNX Runtime, through node:
// onnx/onnx_runtime.h) against the TorchScript policy it was exported from,
// on every task's policy shape; the checker's view of the files; and the
// evaluation backends (runtime, ONNX) giving a task's closed-loop scores.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>

#include "stablebc/common/error.h"
#include "stablebc/models/initialization.h"
#include "stablebc/models/policy.h"
#include "stablebc/models/runtime_export.h"
#include "stablebc/onnx/onnx_export.h"
#include "stablebc/onnx/onnx_runtime.h"
#include "stablebc/tasks/task.h"
#include "tests/support/task_policies.h"
#include "tests/support/test_support.h"

namespace stablebc {
namespace {

using testing::export_task_policy;
using testing::random_states;
using testing::TempDir;

double largest_relative_error(const torch::Tensor& got, const torch::Tensor& want) {
  const auto g = got.to(torch::kFloat64), w = want.to(torch::kFloat64);
  return ((g - w).abs() / w.abs().clamp_min(1.0)).max().item<double>();
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(OnnxExport, EveryTaskMatchesTorchScriptInOnnxRuntime) {
  TempDir dir;
  auto gen = models::make_generator(7);
  for (const auto& name : tasks::task_list()) {
    SCOPED_TRACE(name);
    models::ExportedPolicy policy(export_task_policy(name, dir, gen));
    const auto& i = policy.info();
    const std::string file = dir.file(name + ".onnx");
    models::export_onnx(policy, file);

    const auto info = models::read_onnx_info(file);  // parsed and checked again
    EXPECT_EQ(info.opset, models::kOnnxOpset);
    EXPECT_EQ(info.input, "state");
    EXPECT_EQ(info.output, "action");
    EXPECT_EQ(info.batch_dimension, "batch");
    EXPECT_EQ(info.state_size, i.nx + i.ny);
    EXPECT_EQ(info.nu, i.nu);
    const std::vector<std::pair<std::string, std::string>> task_entry = {{"task", name}};
    EXPECT_NE(std::find(info.metadata.begin(), info.metadata.end(), task_entry[0]), info.metadata.end());

    models::OnnxRuntimeSession session(file, i.nx + i.ny, i.nu);
    const auto states = random_states(name, 10000, i.nx, i.ny, gen).contiguous();
    torch::Tensor expected;
    {
      torch::NoGradGuard no_grad;
      expected = policy.forward(states);
    }
    // The whole batch at once and a few rows alone: the batch dimension is free.
    auto all = session.run(states.data_ptr<float>(), states.size(0));
    const auto got = torch::from_blob(all.data(), {states.size(0), i.nu}, torch::kFloat32);
    const double err = largest_relative_error(got, expected);
    EXPECT_LE(err, 1e-5);
    for (int64_t r : {0, 1, 9999}) {
      auto one = session.run(states[r].data_ptr<float>(), 1);
      EXPECT_LE(largest_relative_error(torch::from_blob(one.data(), {1, i.nu}, torch::kFloat32), expected[r].view({1, -1})),
                1e-5);
    }
    char text[64];
    std::snprintf(text, sizeof text, "%.3g (onnxruntime %s)", err, session.version().c_str());
    RecordProperty(name + "_relative_error", text);
  }
}

TEST(OnnxExport, TanhPoliciesAndNoHiddenLayer) {
  TempDir dir;
  auto gen = models::make_generator(3);
  for (const auto& [activation, hidden] : std::vector<std::pair<models::Activation, std::vector<int64_t>>>{
           {models::Activation::kTanh, {32, 16}}, {models::Activation::kReLU, {}}}) {
    models::Policy p(models::PolicyOptions(3, 2, 2).hidden(hidden).activation(activation));
    p->reset_parameters(gen);
    const std::string pt = dir.file("p.pt"), onnx = dir.file("p.onnx");
    models::export_policy(p, {"bc", "single_integrator", "generic"}, pt);
    models::ExportedPolicy policy(pt);
    models::export_onnx(policy, onnx);
    models::OnnxRuntimeSession session(onnx, 5, 2);
    const auto states = (torch::randn({500, 5}, gen) * 3).contiguous();
    auto a = session.run(states.data_ptr<float>(), 500);
    torch::NoGradGuard no_grad;
    EXPECT_LE(largest_relative_error(torch::from_blob(a.data(), {500, 2}), policy.forward(states)), 1e-5);
  }
}

TEST(OnnxExport, RefusesWhatIsNotAStableBcOnnxModel) {
  TempDir dir;
  auto gen = models::make_generator(2);
  models::ExportedPolicy policy(export_task_policy("intersection", dir, gen));
  const std::string good = dir.file("p.onnx");
  models::export_onnx(policy, good);
  const std::string bytes = read_bytes(good);
  auto write = [&](const std::string& name, const std::string& b) {
    std::ofstream(dir.file(name), std::ios::binary).write(b.data(), static_cast<std::streamsize>(b.size()));
    return dir.file(name);
  };
  EXPECT_THROW_WITH(models::read_onnx_info(dir.file("missing.onnx")), InputError, "missing.onnx", "not found");
  EXPECT_THROW_WITH(models::read_onnx_info(write("cut.onnx", bytes.substr(0, bytes.size() / 2))), InputError,
                    "cut.onnx");
  EXPECT_THROW_WITH(models::read_onnx_info(dir.file("intersection.pt")), InputError, "intersection.pt");
  // A node reading a value nothing makes: parsed fine, refused by the checker.
  std::string renamed = bytes;
  const auto at = renamed.find("normalised");
  ASSERT_NE(at, std::string::npos);
  renamed[at] = 'N';
  EXPECT_THROW_WITH(models::read_onnx_info(write("dangling.onnx", renamed)), InputError, "dangling.onnx",
                    "checker");
  // ONNX Runtime's own reason reaches the message.
  EXPECT_THROW_WITH(models::OnnxRuntimeSession(write("junk.onnx", "not a model"), 4, 2), InputError, "junk.onnx",
                    "ONNX Runtime");
  // The widths are checked against what the model computes.
  EXPECT_THROW_WITH(models::OnnxRuntimeSession(good, 5, 2), InputError, "p.onnx");
  EXPECT_THROW_WITH(models::OnnxRuntimeSession(good, 4, 3), InputError, "p.onnx", "expected 4 and 3");
}

TEST(OnnxExport, SaysHowToInstallOnnxRuntimeWhenItIsMissing) {
  TempDir dir, empty;
  auto gen = models::make_generator(2);
  models::ExportedPolicy policy(export_task_policy("intersection", dir, gen));
  models::export_onnx(policy, dir.file("p.onnx"));
  const char* old = std::getenv("STABLEBC_ONNX_DIR");
  const std::string saved = old ? old : "";
  ::setenv("STABLEBC_ONNX_DIR", empty.path().c_str(), 1);
  EXPECT_THROW_WITH(models::OnnxRuntimeSession(dir.file("p.onnx"), 4, 2), InputError, "policy_server.js");
  testing::write_file(empty.file("policy_server.js"), "");
  EXPECT_THROW_WITH(models::OnnxRuntimeSession(dir.file("p.onnx"), 4, 2), InputError, "not installed",
                    "scripts/setup.sh");
  if (old) ::setenv("STABLEBC_ONNX_DIR", saved.c_str(), 1);
  else ::unsetenv("STABLEBC_ONNX_DIR");
}

// eval --runtime: the same rollouts through each backend. The actions agree to
// float32 rounding (1e-7 relative), but a closed loop feeds them back, so a
// rollout that passes near a decision (a collision threshold, a contact) can
// tip; scores are compared per rollout to 1e-3 relative.
TEST(OnnxExport, EveryBackendGivesTheTasksClosedLoopScores) {
  TempDir dir;
  auto gen = models::make_generator(4);
  for (const auto& name : tasks::task_list()) {
    SCOPED_TRACE(name);
    const auto task = tasks::make_task(name);
    const std::string pt = export_task_policy(name, dir, gen);
    tasks::EvalOptions options;
    options.rollouts = name == "air_hockey" ? 2 : 10;
    std::vector<tasks::EvalResult> results;
    for (const std::string backend : {"torchscript", "runtime", "onnx"}) {
      models::ExportedPolicy policy(pt);
      if (backend == "runtime") policy.set_backend(models::runtime_backend(policy));
      if (backend == "onnx") policy.set_backend(models::onnx_backend(policy));
      EXPECT_EQ(policy.backend_name(), backend);
      results.push_back(task->evaluate(policy, options));
    }
    double largest = 0;
    for (size_t b = 1; b < results.size(); ++b) {
      ASSERT_EQ(results[b].scores.size(), results[0].scores.size());
      for (size_t r = 0; r < results[0].scores.size(); ++r) {
        const double scale = std::max(1.0, std::abs(results[0].scores[r]));
        EXPECT_NEAR(results[b].scores[r], results[0].scores[r], 1e-3 * scale) << "backend " << b << " rollout " << r;
        largest = std::max(largest, std::abs(results[b].scores[r] - results[0].scores[r]) / scale);
      }
    }
    char text[96];
    std::snprintf(text, sizeof text, "mean %.4g; largest relative difference %.3g", results[0].mean, largest);
    RecordProperty(name + "_scores", text);
  }
}

}  // namespace
}  // namespace stablebc
