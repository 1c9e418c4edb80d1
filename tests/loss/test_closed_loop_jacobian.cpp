#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "stablebc/models/policy.h"
#include "stablebc/dynamics/linear.h"
#include "stablebc/dynamics/quadrotor.h"
#include "stablebc/dynamics/single_integrator.h"
#include "stablebc/loss/closed_loop_jacobian.h"
#include "stablebc/loss/stable_bc_loss.h"
#include "tests/support/test_support.h"

namespace stablebc::loss {
namespace {

using stablebc::testing::all_close;

models::Policy double_policy(int64_t nx, int64_t ny, int64_t nu, std::vector<int64_t> hidden,
                             models::Activation act, uint64_t seed) {
  models::Policy p(models::PolicyOptions(nx, ny, nu).hidden(hidden).activation(act));
  p->reset_parameters(models::make_generator(seed));
  p->to(torch::kFloat64);
  return p;
}

// Finite-difference Jacobian of s -> F(s) row by row, in double precision.
torch::Tensor fd_jacobian(const std::function<torch::Tensor(const torch::Tensor&)>& closed,
                          const torch::Tensor& s, double h = 1e-6) {
  torch::NoGradGuard no_grad;
  const int64_t b = s.size(0), ns = s.size(1);
  const int64_t nf = closed(s).size(1);
  auto j = torch::zeros({b, nf, ns}, torch::kFloat64);
  for (int64_t k = 0; k < ns; ++k) {
    auto e = torch::zeros({1, ns}, torch::kFloat64);
    e[0][k] = h;
    j.select(2, k).copy_((closed(s + e) - closed(s - e)) / (2 * h));
  }
  return j;
}

TEST(ClosedLoopJacobian, MatchesFiniteDifferencesForSingleIntegrator) {
  auto policy = double_policy(2, 2, 2, {16, 16}, models::Activation::kTanh, 1);
  dynamics::SingleIntegrator dyn(2);
  auto s = torch::randn({7, 4}, models::make_generator(2), torch::kFloat64);
  const PolicyFn fn = [&](const torch::Tensor& x) { return policy->forward(x); };
  const auto j = closed_loop_jacobian(fn, dyn, s, 2, false, false);
  ASSERT_EQ(j.jacobian.sizes(), (std::vector<int64_t>{7, 2, 4}));
  EXPECT_TRUE(all_close(j.jacobian, fd_jacobian(fn, s), 1e-8));
  EXPECT_TRUE(all_close(j.action, policy->forward(s), 1e-15));
}

TEST(ClosedLoopJacobian, MatchesFiniteDifferencesForQuadrotor) {
  auto policy = double_policy(6, 0, 3, {16, 16}, models::Activation::kTanh, 3);
  policy->set_output_affine(torch::tensor({1.0, 0.4, 0.4}), torch::tensor({9.81, 0.0, 0.0}));
  dynamics::Quadrotor dyn;
  auto s = torch::randn({5, 6}, models::make_generator(4), torch::kFloat64);
  const PolicyFn fn = [&](const torch::Tensor& x) { return policy->forward(x); };
  const auto closed = [&](const torch::Tensor& x) { return dyn.f(x, fn(x)); };
  const auto j = closed_loop_jacobian(fn, dyn, s, 6, false, false);
  ASSERT_EQ(j.jacobian.sizes(), (std::vector<int64_t>{5, 6, 6}));
  EXPECT_TRUE(all_close(j.jacobian, fd_jacobian(closed, s), 1e-7));
}

TEST(ClosedLoopJacobian, LinearSystemGivesAnalyticClosedLoop) {
  // x_dot = A x + B u with the linear policy u = K x + k: the error dynamics are A + B K.
  auto a = torch::tensor({{0.0, 1.0, 0.0}, {-2.0, -0.5, 1.0}, {0.3, 0.0, -1.0}}, torch::kFloat64);
  auto b = torch::tensor({{0.0, 0.0}, {1.0, 0.0}, {0.5, 2.0}}, torch::kFloat64);
  dynamics::Linear dyn(a, b);
  auto policy = double_policy(3, 0, 2, {}, models::Activation::kReLU, 5);
  policy->layers()[0]->bias.data().fill_(0.7);
  const auto k = policy->layers()[0]->weight.detach();
  auto s = torch::randn({4, 3}, models::make_generator(6), torch::kFloat64);
  const PolicyFn fn = [&](const torch::Tensor& x) { return policy->forward(x); };
  const auto j = closed_loop_jacobian(fn, dyn, s, 3, false, false);
  const auto expected = (a + b.matmul(k)).unsqueeze(0).expand({4, 3, 3});
  EXPECT_TRUE(all_close(j.jacobian, expected, 1e-14));
}

// x_dot = u with a modelled environment y_dot = g = -y + 0.5 x: Eq. 7 with
// environment dynamics (Dynamics::ny_modelled, g).
class IntegratorWithEnvironment final : public dynamics::Dynamics {
 public:
  std::string name() const override { return "integrator_with_environment"; }
  int64_t nx() const override { return 2; }
  int64_t nu() const override { return 2; }
  torch::Tensor f(const torch::Tensor&, const torch::Tensor& u) const override { return u; }
  int64_t ny_modelled() const override { return 2; }
  torch::Tensor g(const torch::Tensor& x, const torch::Tensor& y, const torch::Tensor&) const override {
    return -y + 0.5 * x;
  }
};

TEST(ClosedLoopJacobian, ModelledEnvironmentGivesTheFullClosedLoop) {
  // u = K x + M y: A = [[K, M], [0.5 I, -I]] for every sample (nu = 2 < n_F = 4:
  // the chain-rule route).
  IntegratorWithEnvironment dyn;
  auto policy = double_policy(2, 2, 2, {}, models::Activation::kReLU, 8);
  const auto w = policy->layers()[0]->weight.detach();  // [2, 4] = [K M]
  auto s = torch::randn({5, 4}, models::make_generator(9), torch::kFloat64);
  const PolicyFn fn = [&](const torch::Tensor& x) { return policy->forward(x); };
  const auto j = closed_loop_jacobian(fn, dyn, s, 2, /*include_environment=*/true, false);
  auto expected = torch::zeros({4, 4}, torch::kFloat64);
  expected.narrow(0, 0, 2).copy_(w);
  expected.narrow(0, 2, 2).narrow(1, 0, 2).copy_(0.5 * torch::eye(2, torch::kFloat64));
  expected.narrow(0, 2, 2).narrow(1, 2, 2).copy_(-torch::eye(2, torch::kFloat64));
  EXPECT_TRUE(all_close(j.jacobian, expected.unsqueeze(0).expand({5, 4, 4}), 1e-14));
  EXPECT_TRUE(all_close(j.action, fn(s), 1e-14));
  // Without the environment: the robot's rows, [A1 A2] = [K M] (n_F = nu: the direct route).
  const auto robot = closed_loop_jacobian(fn, dyn, s, 2, /*include_environment=*/false, false);
  EXPECT_TRUE(all_close(robot.jacobian, w.unsqueeze(0).expand({5, 2, 4}), 1e-14));
}

TEST(ClosedLoopJacobian, IsDifferentiableWithCreateGraph) {
  auto policy = double_policy(2, 2, 2, {8}, models::Activation::kTanh, 7);
  dynamics::SingleIntegrator dyn(2);
  auto s = torch::randn({3, 4}, models::make_generator(8), torch::kFloat64);
  const PolicyFn fn = [&](const torch::Tensor& x) { return policy->forward(x); };
  const auto j = closed_loop_jacobian(fn, dyn, s, 2, false, true);
  j.jacobian.pow(2).sum().backward();
  const auto& w0 = policy->layers()[0]->weight;
  ASSERT_TRUE(w0.grad().defined());
  EXPECT_GT(w0.grad().abs().sum().item<double>(), 0.0);
}

// The two routes of batched_jacobian compute the same loss and the same
// gradients (the bar: 1e-6 relative), in float32 as training runs,
// for the model-free ReLU policy of the intersection and the model-based tanh
// policy of the quadrotor, at a batch on each side of kStackedRowsLimit.
struct RouteResult {
  double loss;
  std::vector<torch::Tensor> grads;
  int64_t unstable_samples;
};

RouteResult loss_and_grads(models::Policy& policy, const dynamics::Dynamics& dyn, const torch::Tensor& s,
                           const torch::Tensor& u, int64_t nx, LossForm form, JacobianRoute route) {
  StableBcLossOptions o;
  o.form = form;
  o.route = route;
  const PolicyFn fn = [&](const torch::Tensor& x) { return policy->forward(x); };
  auto terms = stable_bc_loss(fn, &dyn, s, u, nx, o);
  policy->zero_grad(/*set_to_none=*/true);
  terms.total.backward();
  RouteResult r{terms.total.item<double>(), {}, terms.eigen.unstable_samples};
  for (const auto& p : policy->parameters()) r.grads.push_back(p.grad().clone());
  return r;
}

double relative(const torch::Tensor& a, const torch::Tensor& b) {
  return ((a - b).norm() / b.norm().clamp_min(1e-30)).item<double>();
}

void expect_routes_agree(models::Policy& policy, const dynamics::Dynamics& dyn, const torch::Tensor& s,
                         const torch::Tensor& u, int64_t nx, LossForm form) {
  const auto stacked = loss_and_grads(policy, dyn, s, u, nx, form, JacobianRoute::kStacked);
  const auto per_output = loss_and_grads(policy, dyn, s, u, nx, form, JacobianRoute::kPerOutput);
  EXPECT_GT(stacked.unstable_samples, 0) << "the eigenvalue term is not active: the check would be empty";
  EXPECT_LE(std::fabs(stacked.loss - per_output.loss), 1e-6 * std::fabs(stacked.loss));
  ASSERT_EQ(stacked.grads.size(), per_output.grads.size());
  for (size_t i = 0; i < stacked.grads.size(); ++i) {
    EXPECT_GT(stacked.grads[i].norm().item<double>(), 0.0) << "parameter " << i << " got no gradient";
    EXPECT_LE(relative(per_output.grads[i], stacked.grads[i]), 1e-6) << "parameter " << i;
  }
  // kAuto is one of the two, bit for bit: stacked up to kStackedRowsLimit rows.
  const auto chosen = loss_and_grads(policy, dyn, s, u, nx, form, JacobianRoute::kAuto);
  const int64_t n_out = policy->forward(s.slice(0, 0, 1)).size(1);
  const auto& expected = n_out * s.size(0) <= kStackedRowsLimit ? stacked : per_output;
  EXPECT_EQ(chosen.loss, expected.loss);
  for (size_t i = 0; i < chosen.grads.size(); ++i)
    EXPECT_TRUE(torch::equal(chosen.grads[i], expected.grads[i])) << "parameter " << i;
}

TEST(JacobianRoutes, AgreeOnTheModelFreeReluLoss) {
  for (int64_t batch : {10, 300}) {
    models::Policy policy(models::PolicyOptions(2, 2, 2).hidden({64, 64}));
    policy->reset_parameters(models::make_generator(5));
    dynamics::SingleIntegrator dyn(2);
    auto gen = models::make_generator(6);
    auto s = torch::rand({batch, 4}, gen) * 20.0 - 10.0;
    auto u = torch::rand({batch, 2}, gen) * 2.0 - 1.0;
    expect_routes_agree(policy, dyn, s, u, 2, LossForm::kModelFree);
  }
}

TEST(JacobianRoutes, AgreeOnTheModelBasedTanhLoss) {
  for (int64_t batch : {8, 200}) {
    models::Policy policy(models::PolicyOptions(6, 0, 3).hidden({64, 64, 64}).activation(models::Activation::kTanh));
    policy->reset_parameters(models::make_generator(7));
    policy->set_output_affine(torch::tensor({1.0, 0.4, 0.4}), torch::tensor({9.81, 0.0, 0.0}));
    dynamics::Quadrotor dyn;
    auto gen = models::make_generator(8);
    auto s = torch::cat({torch::rand({batch, 3}, gen) * 5.0, torch::randn({batch, 3}, gen) * 0.5}, 1);
    auto u = torch::tensor({9.81, 0.0, 0.0}).expand({batch, 3}) + torch::randn({batch, 3}, gen) * 0.2;
    expect_routes_agree(policy, dyn, s, u, 6, LossForm::kModelBased);
  }
}

}  // namespace
}  // namespace stablebc::loss
