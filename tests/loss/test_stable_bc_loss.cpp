#include <gtest/gtest.h>
#include <torch/torch.h>

#include "stablebc/models/policy.h"
#include "stablebc/common/error.h"
#include "stablebc/dynamics/double_integrator.h"
#include "stablebc/dynamics/single_integrator.h"
#include "stablebc/loss/stable_bc_loss.h"
#include "tests/support/test_support.h"

namespace stablebc::loss {
namespace {

struct LossFixture {
  models::Policy policy{models::PolicyOptions(2, 2, 2).hidden({16, 16})};
  dynamics::SingleIntegrator dyn{2};
  torch::Tensor s, u;
  PolicyFn fn;
  LossFixture() {
    policy->reset_parameters(models::make_generator(1));
    auto gen = models::make_generator(2);
    s = torch::rand({32, 4}, gen) * 20 - 10;
    u = torch::rand({32, 2}, gen) * 2 - 1;
    fn = [this](const torch::Tensor& x) { return policy->forward(x); };
  }
};

TEST(StableBcLoss, BcIsTheMeanSquaredError) {
  LossFixture t;
  StableBcLossOptions opt;
  const auto terms = stable_bc_loss(t.fn, nullptr, t.s, t.u, 2, opt);
  EXPECT_FLOAT_EQ(terms.total.item<float>(), torch::mse_loss(t.policy(t.s), t.u).item<float>());
  EXPECT_EQ(terms.eig.item<float>(), 0.0f);
}

TEST(StableBcLoss, GradientReachesEveryWeight) {
  LossFixture t;
  StableBcLossOptions opt;
  opt.form = LossForm::kModelFree;
  opt.lambda_eig = 10.0;
  opt.lambda_a2 = 0.1;
  auto terms = stable_bc_loss(t.fn, &t.dyn, t.s, t.u, 2, opt);
  ASSERT_GT(terms.eigen.unstable_samples, 0) << "the random policy should be unstable somewhere";
  EXPECT_GT(terms.eig.item<float>(), 0.0f);
  EXPECT_GT(terms.a2.item<float>(), 0.0f);
  terms.total.backward();
  for (const auto& p : t.policy->named_parameters()) {
    ASSERT_TRUE(p.value().grad().defined()) << p.key();
    EXPECT_TRUE(torch::isfinite(p.value().grad()).all().item<bool>()) << p.key();
    EXPECT_GT(p.value().grad().abs().sum().item<float>(), 0.0f) << p.key();
  }
}

TEST(StableBcLoss, StabilityTermAloneMovesHiddenWeights) {
  // With the MSE and A2 weights cancelled out, the eigenvalue term must still
  // produce gradient on the first layer: it goes through the double backward.
  LossFixture t;
  StableBcLossOptions opt;
  opt.form = LossForm::kModelFree;
  opt.lambda_a2 = 0.0;
  auto terms = stable_bc_loss(t.fn, &t.dyn, t.s, t.u, 2, opt);
  terms.eig.backward();
  const auto& w0 = t.policy->layers()[0]->weight;
  ASSERT_TRUE(w0.grad().defined());
  EXPECT_GT(w0.grad().abs().sum().item<float>(), 0.0f);
}

TEST(StableBcLoss, ModelBasedWithUnmodelledEnvironmentIsAnError) {
  LossFixture t;
  StableBcLossOptions opt;
  opt.form = LossForm::kModelBased;
  EXPECT_THROW_WITH(stable_bc_loss(t.fn, &t.dyn, t.s, t.u, 2, opt), InputError,
                    "environment dynamics g");
}

TEST(StableBcLoss, DoubleIntegratorWithAStaticEnvironmentUsesTheRobotsBlock) {
  // u = K (q, q_dot) + L y: A = [[0, I], [K_q, K_qd]] (y, a goal, holds still
  // and takes no part); the term is sum ReLU(Re eig(A)) of that matrix.
  const int64_t m = 3, ny = 2;
  auto gen = models::make_generator(5);
  const auto k = torch::randn({m, 2 * m}, gen, torch::kFloat64);
  const auto l = torch::randn({m, ny}, gen, torch::kFloat64);
  const PolicyFn fn = [&](const torch::Tensor& s) {
    return s.narrow(1, 0, 2 * m).matmul(k.t()) + s.narrow(1, 2 * m, ny).matmul(l.t());
  };
  dynamics::DoubleIntegrator dyn(2 * m);
  const auto s = torch::randn({4, 2 * m + ny}, gen, torch::kFloat64);
  StableBcLossOptions opt;
  opt.form = LossForm::kModelBased;
  opt.lambda_eig = 1.0;
  const auto terms = stable_bc_loss(fn, &dyn, s, torch::zeros({4, m}, torch::kFloat64), 2 * m, opt);
  auto a = torch::zeros({2 * m, 2 * m}, torch::kFloat64);
  a.narrow(0, 0, m).narrow(1, m, m).copy_(torch::eye(m, torch::kFloat64));
  a.narrow(0, m, m).copy_(k);
  const double expected = 4 * torch::relu(torch::real(torch::linalg::eigvals(a))).sum().item<double>();
  ASSERT_GT(expected, 0);  // the seed gives an unstable A: the term is not trivially zero
  EXPECT_NEAR(terms.eig.item<double>(), expected, 1e-9 * (1 + expected));
  EXPECT_THROW_WITH(dynamics::DoubleIntegrator(5), InputError, "even");
}

TEST(StableBcLoss, MeanReductionScalesTheEigenvalueTerm) {
  LossFixture t;
  StableBcLossOptions sum_opt;
  sum_opt.form = LossForm::kModelFree;
  auto mean_opt = sum_opt;
  mean_opt.eigen.reduction = Reduction::kMean;
  const auto s = stable_bc_loss(t.fn, &t.dyn, t.s, t.u, 2, sum_opt);
  const auto m = stable_bc_loss(t.fn, &t.dyn, t.s, t.u, 2, mean_opt);
  EXPECT_NEAR(m.eig.item<float>() * 32.0f, s.eig.item<float>(), 1e-4f * s.eig.item<float>());
}

TEST(StableBcLoss, ParsesNames) {
  EXPECT_EQ(parse_loss_form("stable_bc"), LossForm::kModelFree);
  EXPECT_THROW_WITH(parse_loss_form("dagger"), InputError, "dagger");
  EXPECT_THROW_WITH(parse_reduction("max"), InputError, "max");
}

}  // namespace
}  // namespace stablebc::loss
