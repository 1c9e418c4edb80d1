#include <gtest/gtest.h>
#include <torch/torch.h>

#include <sstream>

#include "stablebc/training/fused_adam.h"

namespace stablebc::training {
namespace {

struct Pair {
  std::vector<torch::Tensor> reference, fused;
};

// The same parameters twice, shaped like a small policy's and one larger.
Pair make_params(torch::Dtype dtype) {
  torch::manual_seed(0);
  Pair out;
  for (auto shape : std::vector<std::vector<int64_t>>{{64, 4}, {64}, {64, 64}, {2, 64}, {2}, {300, 37}}) {
    auto t = torch::randn(shape, torch::TensorOptions().dtype(dtype));
    out.reference.push_back(t.clone().requires_grad_(true));
    out.fused.push_back(t.clone().requires_grad_(true));
  }
  return out;
}

// Gives both sets the same gradients; parameter `skip` gets none.
void set_grads(Pair& p, int step, size_t skip = 99) {
  for (size_t i = 0; i < p.reference.size(); ++i) {
    if (i == skip) {
      p.reference[i].mutable_grad() = torch::Tensor();
      p.fused[i].mutable_grad() = torch::Tensor();
      continue;
    }
    auto g = torch::randn(p.reference[i].sizes(), p.reference[i].options().requires_grad(false)) *
             (step % 7 + 0.1);
    p.reference[i].mutable_grad() = g.clone();
    p.fused[i].mutable_grad() = g.clone();
  }
}

double max_relative_difference(const Pair& p) {
  double worst = 0;
  for (size_t i = 0; i < p.reference.size(); ++i) {
    auto diff = (p.reference[i] - p.fused[i]).abs() / p.reference[i].abs().clamp_min(1e-30);
    worst = std::max(worst, diff.max().item<double>());
  }
  return worst;
}

class FusedAdamMatches : public ::testing::TestWithParam<std::tuple<torch::Dtype, double>> {};

TEST_P(FusedAdamMatches, TorchAdamOverManySteps) {
  const auto [dtype, weight_decay] = GetParam();
  auto p = make_params(dtype);
  const auto options = torch::optim::AdamOptions(1e-3).weight_decay(weight_decay);
  torch::optim::Adam reference(p.reference, options);
  FusedAdam fused(p.fused, options);
  for (int s = 0; s < 200; ++s) {
    set_grads(p, s, /*skip=*/s % 50 == 3 ? 1 : 99);  // now and then a parameter without gradient
    reference.step();
    fused.step();
  }
  // Bit for bit on a machine whose LibTorch kernels use FMA (AVX2); 1e-6 anywhere.
  EXPECT_LE(max_relative_difference(p), 1e-6);
  EXPECT_FALSE(torch::equal(p.fused[0], make_params(dtype).fused[0])) << "the parameters did not move";
}

INSTANTIATE_TEST_SUITE_P(DtypesAndDecay, FusedAdamMatches,
                         ::testing::Combine(::testing::Values(torch::kFloat32, torch::kFloat64),
                                            ::testing::Values(0.0, 0.01)));

TEST(FusedAdam, StateLoadsIntoTorchAdamAndBack) {
  auto p = make_params(torch::kFloat32);
  torch::optim::Adam reference(p.reference, torch::optim::AdamOptions(1e-3));
  FusedAdam fused(p.fused, torch::optim::AdamOptions(1e-3));
  for (int s = 0; s < 20; ++s) {
    set_grads(p, s);
    reference.step();
    fused.step();
  }
  // The fused state continues in torch::optim::Adam, the torch state in FusedAdam.
  std::stringstream fused_state, torch_state;
  {
    torch::serialize::OutputArchive a, b;
    fused.save(a);
    reference.save(b);
    a.save_to(fused_state);
    b.save_to(torch_state);
  }
  torch::optim::Adam reference2(p.fused, torch::optim::AdamOptions(1e-3));
  FusedAdam fused2(p.reference, torch::optim::AdamOptions(1e-3));
  torch::serialize::InputArchive a, b;
  a.load_from(fused_state);
  b.load_from(torch_state);
  reference2.load(a);
  fused2.load(b);
  for (int s = 20; s < 40; ++s) {
    set_grads(p, s);
    reference2.step();  // on the parameters FusedAdam moved so far
    fused2.step();      // on the parameters torch::optim::Adam moved so far
  }
  EXPECT_LE(max_relative_difference(p), 1e-6);
}

TEST(FusedAdam, AmsgradGoesThroughTorchAdam) {
  auto p = make_params(torch::kFloat32);
  const auto options = torch::optim::AdamOptions(1e-3).amsgrad(true);
  torch::optim::Adam reference(p.reference, options);
  FusedAdam fused(p.fused, options);
  for (int s = 0; s < 10; ++s) {
    set_grads(p, s);
    reference.step();
    fused.step();
  }
  for (size_t i = 0; i < p.reference.size(); ++i) EXPECT_TRUE(torch::equal(p.reference[i], p.fused[i]));
}

}  // namespace
}  // namespace stablebc::training
