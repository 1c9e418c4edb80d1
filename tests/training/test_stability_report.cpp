// stability_report on policies whose closed loop is known in closed form:
// with x_dot = u and u = K x + M y, A1 = K and A2 = M for every row.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "stablebc/dynamics/dynamics.h"
#include "stablebc/models/policy.h"
#include "stablebc/training/stability_report.h"

namespace stablebc {
namespace {

datasets::Dataset random_rows(int64_t n, int64_t ny) {
  torch::manual_seed(1);
  std::vector<int64_t> episode(n, 0), t(n);
  for (int64_t r = 0; r < n; ++r) t[r] = r;
  return datasets::make_dataset(torch::randn({n, 2}, torch::kFloat64), torch::randn({n, ny}, torch::kFloat64),
                                torch::zeros({n, 2}, torch::kFloat64), episode, t);
}

loss::PolicyFn linear_policy(torch::Tensor k, torch::Tensor m) {
  return [k, m](const torch::Tensor& s) {
    auto u = s.narrow(1, 0, 2).matmul(k.t().to(s.dtype()));
    if (m.defined()) u = u + s.narrow(1, 2, m.size(1)).matmul(m.t().to(s.dtype()));
    return u;
  };
}

TEST(StabilityReport, AStableLinearPolicyIsStableOnEveryRow) {
  const auto dyn = dynamics::make_dynamics("single_integrator", 2);
  const auto k = torch::tensor({{-1.0, 0.0}, {0.0, -2.0}}, torch::kFloat64);
  const auto m = torch::tensor({{3.0, 0.0}, {0.0, 4.0}}, torch::kFloat64);
  const auto r = training::stability_report(linear_policy(k, m), *dyn, random_rows(20, 2));
  EXPECT_EQ(r.rows, 20);
  EXPECT_EQ(r.stable_fraction, 1.0);
  EXPECT_NEAR(r.max_real_eig.min, -1.0, 1e-12);
  EXPECT_NEAR(r.max_real_eig.max, -1.0, 1e-12);
  EXPECT_NEAR(r.a2_norm.mean, 5.0, 1e-12);  // ||diag(3, 4)||_F
}

TEST(StabilityReport, AnUnstableDirectionIsFoundAndReported) {
  const auto dyn = dynamics::make_dynamics("single_integrator", 2);
  // Eigenvalues 0.5 and -1 on every row: no row is stable.
  const auto r = training::stability_report(
      linear_policy(torch::tensor({{0.5, 0.0}, {0.0, -1.0}}, torch::kFloat64), {}), *dyn, random_rows(10, 0));
  EXPECT_EQ(r.stable_fraction, 0.0);
  EXPECT_NEAR(r.max_real_eig.p50, 0.5, 1e-12);
  EXPECT_EQ(r.a2_norm.max, 0.0);  // no y columns
  // A rotation with growth, eigenvalues 0.2 +- 1i: complex pairs count by their real part.
  const auto spiral = training::stability_report(
      linear_policy(torch::tensor({{0.2, -1.0}, {1.0, 0.2}}, torch::kFloat64), {}), *dyn, random_rows(10, 0));
  EXPECT_EQ(spiral.stable_fraction, 0.0);
  EXPECT_NEAR(spiral.max_real_eig.max, 0.2, 1e-12);
  EXPECT_NE(training::report_json(r).find("stable_fraction"), std::string::npos);
}

// A policy that answers in float32 (as an exported one does) on the
// quadrotor's model-based dynamics: the report runs in double and gives what
// the same policy in double gives, to float32 precision.
TEST(StabilityReport, AFloatPolicyOnModelBasedDynamicsIsReported) {
  const auto dyn = dynamics::make_dynamics("quadrotor", 6);
  torch::manual_seed(3);
  const int64_t n = 12;
  std::vector<int64_t> episode(n, 0), t(n);
  for (int64_t r = 0; r < n; ++r) t[r] = r;
  const auto rows = datasets::make_dataset(torch::randn({n, 6}, torch::kFloat64) * 0.1,
                                           torch::zeros({n, 0}, torch::kFloat64), torch::zeros({n, 3}, torch::kFloat64),
                                           episode, t);
  const auto k = torch::randn({3, 6}, torch::kFloat64);
  const loss::PolicyFn in_double = [k](const torch::Tensor& s) { return torch::tanh(s.matmul(k.t())); };
  const loss::PolicyFn in_float = [k](const torch::Tensor& s) {
    return torch::tanh(s.to(torch::kFloat32).matmul(k.t().to(torch::kFloat32)));
  };
  const auto d = training::stability_report(in_double, *dyn, rows);
  const auto f = training::stability_report(in_float, *dyn, rows);
  EXPECT_EQ(f.rows, n);
  EXPECT_EQ(f.stable_fraction, d.stable_fraction);
  EXPECT_NEAR(f.max_real_eig.p50, d.max_real_eig.p50, 1e-5);
  EXPECT_NEAR(f.max_real_eig.max, d.max_real_eig.max, 1e-5);
}

}  // namespace
}  // namespace stablebc
