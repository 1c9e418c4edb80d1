#include <gtest/gtest.h>
#include <torch/torch.h>

#include "stablebc/models/policy.h"
#include "stablebc/loss/eigen_term.h"
#include "tests/support/test_support.h"

namespace stablebc::loss {
namespace {

using stablebc::testing::all_close;
using stablebc::testing::finite_difference_gradient;

struct Evaluated {
  double value;
  torch::Tensor grad;
  EigenTerm term;
};

Evaluated evaluate(const torch::Tensor& a, const EigenTermOptions& opt = {}) {
  auto leaf = a.detach().to(torch::kFloat64).clone().requires_grad_(true);
  auto term = eigen_term(leaf, opt);
  const double value = term.value.item<double>();
  if (term.value.requires_grad()) term.value.backward();
  auto grad = leaf.grad().defined() ? leaf.grad() : torch::zeros_like(leaf);
  return {value, grad, term};
}

double value_of(const torch::Tensor& a) {
  return torch::relu(torch::real(torch::linalg::eigvals(a))).sum().item<double>();
}

torch::Tensor m2(double a, double b, double c, double d) {
  return torch::tensor({{a, b}, {c, d}}, torch::kFloat64).unsqueeze(0);
}

TEST(EigenTerm, StableMatrixContributesNothing) {
  const auto r = evaluate(m2(-1.0, 0.3, 0.2, -2.0));
  EXPECT_EQ(r.value, 0.0);
  EXPECT_EQ(r.term.unstable_samples, 0);
  EXPECT_TRUE(all_close(r.grad, torch::zeros({1, 2, 2}, torch::kFloat64), 0.0));
}

TEST(EigenTerm, UnstableDiagonalMatrix) {
  // Eigenvalues 1.5 and -2: the term is 1.5 and its gradient selects that eigenvalue.
  const auto r = evaluate(m2(1.5, 0.0, 0.0, -2.0));
  EXPECT_NEAR(r.value, 1.5, 1e-14);
  EXPECT_EQ(r.term.positive_eigs, 1);
  EXPECT_TRUE(all_close(r.grad, m2(1.0, 0.0, 0.0, 0.0), 1e-12));
}

TEST(EigenTerm, ComplexPairWithPositiveRealPart) {
  // [[a, -b], [b, a]] has eigenvalues a +- ib: the term is 2a, the gradient of the trace is I.
  const auto r = evaluate(m2(0.4, -3.0, 3.0, 0.4));
  EXPECT_NEAR(r.value, 0.8, 1e-13);
  EXPECT_EQ(r.term.positive_eigs, 2);
  EXPECT_TRUE(all_close(r.grad, m2(1.0, 0.0, 0.0, 1.0), 1e-12));
}

TEST(EigenTerm, GradientMatchesFiniteDifferences2x2And6x6) {
  auto gen = models::make_generator(11);
  for (int64_t n : {2, 6}) {
    // 16 samples: stable ones, fully unstable ones (trace path) and mixed ones (eigvals).
    auto a = torch::randn({16, n, n}, gen, torch::kFloat64) + 0.3 * torch::eye(n, torch::kFloat64);
    const auto r = evaluate(a);
    ASSERT_GT(r.term.unstable_samples, 0) << "n = " << n;
    EXPECT_NEAR(r.value, value_of(a), 1e-12 * (1 + r.value));
    const auto fd = finite_difference_gradient(value_of, a, 1e-6);
    EXPECT_TRUE(all_close(r.grad, fd, 1e-6, 1e-6)) << "n = " << n;
  }
}

TEST(EigenTerm, SixBySixWithKnownEigenvalues) {
  // P diag(l) P^-1 with l = (0.5, 0.25, -1, -2, -3, -4): the term is 0.75.
  auto p = torch::randn({6, 6}, models::make_generator(12), torch::kFloat64) +
           3 * torch::eye(6, torch::kFloat64);
  auto l = torch::tensor({0.5, 0.25, -1.0, -2.0, -3.0, -4.0}, torch::kFloat64);
  auto a = p.matmul(torch::diag(l)).matmul(torch::inverse(p)).unsqueeze(0);
  const auto r = evaluate(a);
  EXPECT_NEAR(r.value, 0.75, 1e-10);
  EXPECT_EQ(r.term.positive_eigs, 2);
  // d(sum of selected eigenvalues)/dA = (P E P^-1)^T, E selecting the two unstable ones.
  auto e = torch::diag(torch::tensor({1.0, 1.0, 0.0, 0.0, 0.0, 0.0}, torch::kFloat64));
  auto expected = p.matmul(e).matmul(torch::inverse(p)).t().unsqueeze(0);
  EXPECT_TRUE(all_close(r.grad, expected, 1e-9));
}

TEST(EigenTerm, FullyUnstableDefectiveMatricesUseTheTrace) {
  // Jordan blocks with an unstable eigenvalue: every eigenvalue is unstable, so
  // the term is tr(A) with gradient I, finite although A is defective.
  auto jordan2 = m2(1.0, 1.0, 0.0, 1.0);
  auto jordan6 = (torch::eye(6, torch::kFloat64) * 0.5 + torch::diag(torch::ones({5}, torch::kFloat64), 1))
                     .unsqueeze(0);
  for (const auto& a : {jordan2, jordan6}) {
    const auto r = evaluate(a);
    const int64_t n = a.size(1);
    EXPECT_EQ(r.term.skipped_defective, 0);
    EXPECT_EQ(r.term.positive_eigs, n);
    EXPECT_NEAR(r.value, a[0].trace().item<double>(), 1e-12);
    EXPECT_TRUE(all_close(r.grad, torch::eye(n, torch::kFloat64).unsqueeze(0), 0.0));
  }
}

TEST(EigenTerm, MixedDefectiveSixBySixIsLeftOut) {
  // A Jordan block at +0.5 beside stable eigenvalues -1..-4: the unstable pair
  // is defective and its eigenvalue gradient is unbounded; the sample is left
  // out, the diagonal sample beside it still counts.
  auto a = torch::diag(torch::tensor({0.5, 0.5, -1.0, -2.0, -3.0, -4.0}, torch::kFloat64));
  a[0][1] = 1.0;
  auto other = torch::diag(torch::tensor({0.25, -1.0, -2.0, -3.0, -4.0, -5.0}, torch::kFloat64));
  const auto r = evaluate(torch::stack({a, other}));
  EXPECT_EQ(r.term.skipped_defective, 1);
  EXPECT_EQ(r.term.unstable_samples, 2);
  EXPECT_NEAR(r.value, 0.25, 1e-12);
  EXPECT_TRUE(torch::isfinite(r.grad).all().item<bool>());
  EXPECT_EQ(r.grad[0].abs().sum().item<double>(), 0.0);
}

TEST(EigenTerm, NearlyDefectiveMatrixIsFilteredBeforeItsGradientExplodes) {
  // [[0, 1], [e, 0]] has eigenvalues +-sqrt(e): one unstable, nearly defective for
  // tiny e, and d sqrt(e) / de = 1 / (2 sqrt(e)) explodes. Without the filter:
  const auto a = m2(0.0, 1.0, 1e-14, 0.0);
  EigenTermOptions off;
  off.defect_tol = 0.0;
  const auto raw = evaluate(a, off);
  EXPECT_GT(raw.grad.abs().max().item<double>(), 1e6);
  const auto guarded = evaluate(a);
  EXPECT_EQ(guarded.term.skipped_defective, 1);
  EXPECT_EQ(guarded.grad.abs().max().item<double>(), 0.0);
}

TEST(EigenTerm, BackwardGuardZeroesNonFiniteSamples) {
  auto grad = torch::ones({3, 2, 2}, torch::kFloat64);
  grad[1][0][1] = NAN;
  grad[2][1][1] = INFINITY;
  int64_t zeroed = 0;
  const auto out = zero_nonfinite_samples(grad, &zeroed);
  EXPECT_EQ(zeroed, 2);
  EXPECT_TRUE(torch::equal(out[0], grad[0]));
  EXPECT_EQ(out[1].abs().sum().item<double>(), 0.0);
  EXPECT_EQ(out[2].abs().sum().item<double>(), 0.0);
}

TEST(EigenTerm, NonFiniteMatricesAreSkippedNotPassedToLapack) {
  auto a = torch::cat({m2(NAN, 0.0, 0.0, 1.0), m2(INFINITY, 0.0, 0.0, 1.0), m2(1.0, 0.0, 0.0, 2.0)});
  const auto r = evaluate(a);
  EXPECT_EQ(r.term.skipped_nonfinite, 2);
  EXPECT_NEAR(r.value, 3.0, 1e-14);
  EXPECT_TRUE(torch::isfinite(r.grad).all().item<bool>());
  auto six = torch::full({1, 6, 6}, NAN, torch::kFloat64);
  EXPECT_EQ(evaluate(six).term.skipped_nonfinite, 1);
}

TEST(EigenTerm, MeanReductionDividesByBatch) {
  auto a = torch::cat({m2(1.5, 0.0, 0.0, -2.0), m2(-1.0, 0.0, 0.0, -1.5)});
  EigenTermOptions opt;
  opt.reduction = Reduction::kMean;
  EXPECT_NEAR(evaluate(a, opt).value, 0.75, 1e-14);
}

}  // namespace
}  // namespace stablebc::loss
