// The LibTorch-free runtime against the TorchScript policy it was exported
// from, on every task's policy shape (the visual task with its encoder), in
// float and double; and its weights file refusing damaged or foreign files.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>

#include "stablebc/models/initialization.h"
#include "stablebc/models/runtime_export.h"
#include "stablebc/runtime/policy_runtime.h"
#include "stablebc/tasks/task.h"
#include "tests/support/task_policies.h"
#include "tests/support/test_support.h"

namespace stablebc {
namespace {

using testing::export_task_policy;
using testing::TempDir;

template <class Scalar>
double largest_relative_error(runtime::PolicyRuntime<Scalar>& rt, const torch::Tensor& states,
                              const torch::Tensor& expected) {
  const auto s = states.to(c10::CppTypeToScalarType<Scalar>::value).contiguous();
  std::vector<Scalar> action(static_cast<size_t>(rt.nu()));
  double worst = 0;
  const auto e = expected.to(torch::kFloat64).contiguous();
  for (int64_t r = 0; r < s.size(0); ++r) {
    rt.act(s.template data_ptr<Scalar>() + r * s.size(1), action.data());
    for (int64_t j = 0; j < rt.nu(); ++j) {
      const double want = e[r][j].item<double>();
      worst = std::max(worst, std::abs(static_cast<double>(action[static_cast<size_t>(j)]) - want) /
                                  std::max(1.0, std::abs(want)));
    }
  }
  return worst;
}

TEST(PolicyRuntime, ActsAsTheTorchScriptPolicyOnEveryTask) {
  TempDir dir;
  auto gen = models::make_generator(5);
  for (const auto& name : tasks::task_list()) {
    SCOPED_TRACE(name);
    models::ExportedPolicy policy(export_task_policy(name, dir, gen));
    models::export_runtime(policy, dir.file(name + ".sbcw"));
    runtime::PolicyRuntime<float> f(dir.file(name + ".sbcw"));
    runtime::PolicyRuntime<double> d(dir.file(name + ".sbcw"));
    EXPECT_EQ(f.nx(), policy.info().nx);
    EXPECT_EQ(f.ny(), policy.info().ny);
    EXPECT_EQ(f.task(), name);
    // 10,000 states around the normalisation's range (visual: pixels 0..255).
    const auto states = testing::random_states(name, 10000, f.nx(), f.ny(), gen).to(torch::kFloat64);
    torch::Tensor expected;
    {
      torch::NoGradGuard no_grad;
      expected = policy.forward(states.to(torch::kFloat32));
    }
    const double ef = largest_relative_error(f, states.to(torch::kFloat32), expected);
    const double ed = largest_relative_error(d, states.to(torch::kFloat32).to(torch::kFloat64), expected);
    // Float32 sums round differently in the two: the bound grows with the
    // terms of the widest layer's sums (1e-6 for the paper's 64-wide layers).
    const auto hidden = tasks::make_task(name)->train_defaults().hidden;
    const double widest = hidden.empty() ? 1.0 : static_cast<double>(*std::max_element(hidden.begin(), hidden.end()));
    const double bound = 1e-6 * std::max(1.0, widest / 64.0);
    EXPECT_LE(ef, bound) << "float";
    EXPECT_LE(ed, bound) << "double";
    char text[64];
    std::snprintf(text, sizeof text, "float %.3g, double %.3g", ef, ed);
    RecordProperty(name + "_relative_error", text);
  }
}

TEST(PolicyRuntime, RefusesDamagedAndForeignWeightFiles) {
  TempDir dir;
  auto gen = models::make_generator(2);
  models::ExportedPolicy policy(export_task_policy("intersection", dir, gen));
  const std::string good = dir.file("p.sbcw");
  models::export_runtime(policy, good);
  std::ifstream in(good, std::ios::binary);
  const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  auto write = [&](const std::string& name, const std::string& b) {
    std::ofstream(dir.file(name), std::ios::binary).write(b.data(), static_cast<std::streamsize>(b.size()));
    return dir.file(name);
  };
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  using runtime::LoadError;
  EXPECT_THROW_WITH(runtime::load_weights(dir.file("missing.sbcw")), LoadError, "missing.sbcw", "not found");
  EXPECT_THROW_WITH(runtime::load_weights(write("flip.sbcw", flipped)), LoadError, "flip.sbcw", "CRC-32");
  EXPECT_THROW_WITH(runtime::load_weights(write("cut.sbcw", bytes.substr(0, 100))), LoadError, "cut.sbcw");
  EXPECT_THROW_WITH(runtime::load_weights(dir.file("intersection.pt")), LoadError, "not a stablebc runtime weights");
  EXPECT_THROW_WITH(runtime::load_weights(write("empty.sbcw", "")), LoadError, "empty.sbcw");
  // A file whose CRC is right but whose sizes are not: the checks after the CRC.
  auto w = runtime::load_weights(good);
  w.input_std[0] = 0;
  runtime::save_weights(w, dir.file("zero_std.sbcw"));
  EXPECT_THROW_WITH(runtime::load_weights(dir.file("zero_std.sbcw")), LoadError, "input_std");
  w = runtime::load_weights(good);
  w.layers[1].in += 1;
  w.layers[1].weight.resize(static_cast<size_t>(w.layers[1].out * w.layers[1].in));
  runtime::save_weights(w, dir.file("unchained.sbcw"));
  EXPECT_THROW_WITH(runtime::load_weights(dir.file("unchained.sbcw")), LoadError, "do not chain");
}

}  // namespace
}  // namespace stablebc
