#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>

#include "stablebc/models/policy.h"
#include "stablebc/loss/eigen_term.h"
#include "stablebc/loss/hurwitz.h"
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

// The plain term: every sample through the differentiable eigvals.
Evaluated evaluate_plain(const torch::Tensor& a) {
  auto leaf = a.detach().to(torch::kFloat64).clone().requires_grad_(true);
  auto value = torch::relu(torch::real(torch::linalg::eigvals(leaf))).sum();
  value.backward();
  return {value.item<double>(), leaf.grad(), {}};
}

TEST(EigenTerm, CertificatesDecideWithoutEigenvaluesAndMatchThePlainTerm) {
  // Beyond the Routh test's n <= 16 too: samples whose symmetric part is
  // definite (either sign) and diagonally dominant ones are decided without
  // eigenvalues; the rest go through eigvals. Value and gradient equal the
  // plain term's (every sample through eigvals) to 1e-6 relative.
  auto gen = models::make_generator(21);
  for (int64_t n : {3, 7, 14, 32, 64}) {
    SCOPED_TRACE(n);
    const auto eye = torch::eye(n, torch::kFloat64);
    const auto noise = [&](int64_t k, double s) { return s * torch::randn({k, n, n}, gen, torch::kFloat64) / std::sqrt(n); };
    const auto stable = noise(6, 0.5) - 2.0 * eye;         // symmetric part about -2 I: certified
    const auto unstable = noise(5, 0.5) + 2.0 * eye;       // about +2 I: every eigenvalue unstable, the trace
    const auto dominant = -(static_cast<double>(n) + 1) * eye + torch::rand({3, n, n}, gen, torch::kFloat64);  // Gershgorin
    const auto mixed = noise(4, 1.0) + torch::diag(torch::linspace(-3, 1, n, torch::kFloat64));
    const auto a = torch::cat({stable, unstable, dominant, mixed});
    const auto fast = evaluate(a);
    const auto plain = evaluate_plain(a);
    EXPECT_EQ(fast.term.certified_samples, 6 + 5 + 3);
    EXPECT_EQ(fast.term.eigvals_samples, 4);
    EXPECT_EQ(fast.term.unstable_samples, 5 + 4);
    EXPECT_NEAR(fast.value, plain.value, 1e-6 * std::max(1.0, plain.value));
    EXPECT_TRUE(all_close(fast.grad, plain.grad, 1e-6, 1e-6));
  }
}

TEST(EigenTerm, UnscreenedSamplesBeyondTheRouthSizesMatchThePlainTerm) {
  // More than 16 undecided samples at n > 6 (beyond the paper's sizes), nearly all mixed: the Schur
  // screen is skipped after its probe and eigvals classifies them; some
  // stable and fully unstable ones that no certificate decides are among
  // them. With few mixed ones the screen stays. Value and gradient equal the
  // plain term's either way.
  auto gen = models::make_generator(22);
  for (int64_t n : {7, 14, 17, 32}) {
    SCOPED_TRACE(n);
    const auto noise = [&](int64_t k) { return torch::randn({k, n, n}, gen, torch::kFloat64) / std::sqrt(n); };
    const auto diag = [&](double lo, double hi) { return torch::diag(torch::linspace(lo, hi, n, torch::kFloat64)); };
    // Blocks [[r, 10], [-0.1, r]] (eigenvalues r +- i): stable (r < 0) or fully
    // unstable (r > 0), yet no certificate decides them (discs of radius 10,
    // an indefinite symmetric part).
    const auto rotations = [&](double r) {
      auto a = torch::zeros({n, n}, torch::kFloat64);
      for (int64_t i = 0; i + 1 < n; i += 2) {
        a[i][i] = r, a[i + 1][i + 1] = r, a[i][i + 1] = 10.0, a[i + 1][i] = -0.1;
      }
      if (n % 2 == 1) a[n - 1][n - 1] = r;
      return a.unsqueeze(0);
    };
    const auto stable = rotations(-0.5), unstable = rotations(0.5);
    const auto mostly_mixed = torch::cat({noise(30) + diag(-3, 1), stable, unstable});
    const auto mostly_stable = torch::cat({stable.expand({30, n, n}), noise(3) + diag(-3, 1)});
    // Up to n = 16 the Routh test certifies the stable blocks.
    const bool routh = n <= kMaxHurwitzOrder;
    for (const auto& a : {mostly_mixed, mostly_stable}) {
      const auto fast = evaluate(a);
      const auto plain = evaluate_plain(a);
      EXPECT_EQ(fast.term.certified_samples, !routh ? 0 : a.size(0) == 32 ? 1 : 30);
      EXPECT_NEAR(fast.value, plain.value, 1e-6 * std::max(1.0, plain.value));
      EXPECT_TRUE(all_close(fast.grad, plain.grad, 1e-6, 1e-6));
    }
    EXPECT_EQ(evaluate(mostly_mixed).term.eigvals_samples, routh ? 31 : 32);  // 16 probed (all mixed), the rest unscreened
    EXPECT_EQ(evaluate(mostly_stable).term.eigvals_samples, 3);                    // screened: only the mixed
  }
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

// ---- the discrete criterion: ReLU(|eig(I + dt A)| - (1 - margin)) ----------

EigenTermOptions discrete(double dt, double margin = 0.0) {
  EigenTermOptions o;
  o.stability = Stability::kDiscrete;
  o.dt = dt;
  o.margin = margin;
  return o;
}

// Independent of eigen_term: the 2x2 one-step map's eigenvalues by the quadratic formula.
double discrete_value_2x2(const torch::Tensor& a, double dt, double margin) {
  double total = 0;
  for (int64_t b = 0; b < a.size(0); ++b) {
    const double m00 = 1 + dt * a[b][0][0].item<double>(), m01 = dt * a[b][0][1].item<double>();
    const double m10 = dt * a[b][1][0].item<double>(), m11 = 1 + dt * a[b][1][1].item<double>();
    const double half_tr = 0.5 * (m00 + m11), disc = 0.25 * (m00 - m11) * (m00 - m11) + m01 * m10;
    double mod[2];
    if (disc >= 0) mod[0] = std::fabs(half_tr + std::sqrt(disc)), mod[1] = std::fabs(half_tr - std::sqrt(disc));
    else mod[0] = mod[1] = std::sqrt(half_tr * half_tr - disc);  // |re +- i im|
    for (double m : mod) total += std::max(0.0, m - (1 - margin));
  }
  return total;
}

TEST(EigenTermDiscrete, ContinuouslyStableButSteppedDivergentIsPenalised) {
  // Eigenvalues -2.5 and -0.5: Re < 0 passes the continuous test, but the
  // stepped loop x + A x has eigenvalues -1.5 (diverging) and 0.5.
  const auto a = m2(-2.5, 0.0, 0.0, -0.5);
  EXPECT_EQ(evaluate(a).value, 0.0);
  const auto r = evaluate(a, discrete(1.0));
  EXPECT_NEAR(r.value, 0.5, 1e-14);
  EXPECT_EQ(r.term.positive_eigs, 1);
  // d|1 + a00| / d a00 = sign(-1.5) = -1: the gradient pulls a00 back towards -2.
  EXPECT_TRUE(all_close(r.grad, m2(-1.0, 0.0, 0.0, 0.0), 1e-12));
  // With dt = 0.5 the map is inside the circle: nothing to penalise.
  EXPECT_EQ(evaluate(a, discrete(0.5)).value, 0.0);
}

TEST(EigenTermDiscrete, MarginShrinksTheRadius) {
  // Eigenvalues 0 and -1 with dt = 1: mu = 1 and 0; radius 0.9 leaves 0.1.
  const auto r = evaluate(m2(0.0, 0.0, 0.0, -1.0), discrete(1.0, 0.1));
  EXPECT_NEAR(r.value, 0.1, 1e-14);
  EXPECT_EQ(evaluate(m2(0.0, 0.0, 0.0, -1.0), discrete(1.0)).value, 0.0);  // |mu| = 1 is not beyond 1
}

TEST(EigenTermDiscrete, ValueAndGradientMatchAnIndependentFormulaAndFiniteDifferences) {
  auto gen = models::make_generator(21);
  const double dt = 0.4, margin = 0.05;
  auto a = 2.0 * torch::randn({32, 2, 2}, gen, torch::kFloat64);
  const auto r = evaluate(a, discrete(dt, margin));
  ASSERT_GT(r.term.unstable_samples, 4);
  ASSERT_LT(r.term.unstable_samples, 32);  // both sides of the circle are covered
  EXPECT_NEAR(r.value, discrete_value_2x2(a, dt, margin), 1e-12 * (1 + r.value));
  const auto fd = finite_difference_gradient([&](const torch::Tensor& x) { return discrete_value_2x2(x, dt, margin); },
                                             a, 1e-6);
  EXPECT_TRUE(all_close(r.grad, fd, 1e-6, 1e-6));
}

TEST(EigenTermDiscrete, SixBySixGradientMatchesFiniteDifferences) {
  auto gen = models::make_generator(22);
  const double dt = 0.01;  // the quadrotor's step
  auto a = 60.0 * torch::randn({8, 6, 6}, gen, torch::kFloat64) - 50.0 * torch::eye(6, torch::kFloat64);
  auto value = [&](const torch::Tensor& x) {
    const auto mu = torch::linalg::eigvals(torch::eye(6, torch::kFloat64) + dt * x);
    return torch::relu(torch::abs(mu) - 1.0).sum().item<double>();
  };
  const auto r = evaluate(a, discrete(dt));
  ASSERT_GT(r.term.unstable_samples, 0);
  EXPECT_NEAR(r.value, value(a), 1e-10 * (1 + r.value));
  EXPECT_TRUE(all_close(r.grad, finite_difference_gradient(value, a, 1e-6), 1e-5, 1e-5));
}

TEST(EigenTermDiscrete, CoincidentEigenvaluesBeyondTheCircleUseTheTrace) {
  // A = -3 I: mu = -2 twice, defective for eigvals' gradient; |tr M| - 2 = 2 exactly.
  const auto r = evaluate(m2(-3.0, 0.0, 0.0, -3.0), discrete(1.0));
  EXPECT_NEAR(r.value, 2.0, 1e-14);
  EXPECT_EQ(r.term.skipped_defective, 0);
  EXPECT_TRUE(all_close(r.grad, m2(-1.0, 0.0, 0.0, -1.0), 1e-14));
  // Coincident but straddling nothing: inside the circle, no contribution.
  EXPECT_EQ(evaluate(m2(-0.5, 0.0, 0.0, -0.5), discrete(1.0)).value, 0.0);
  // A Jordan block with mu = 1.5 twice: real, one sign, beyond: the trace again.
  const auto j = evaluate(m2(0.5, 1.0, 0.0, 0.5), discrete(1.0));
  EXPECT_NEAR(j.value, 1.0, 1e-14);
  EXPECT_TRUE(torch::isfinite(j.grad).all().item<bool>());
}

TEST(EigenTermDiscrete, NonFiniteSamplesAreSkippedAndBadOptionsRefused) {
  auto a = torch::cat({m2(NAN, 0.0, 0.0, -3.0), m2(-2.5, 0.0, 0.0, -0.5)});
  const auto r = evaluate(a, discrete(1.0));
  EXPECT_EQ(r.term.skipped_nonfinite, 1);
  EXPECT_NEAR(r.value, 0.5, 1e-14);
  EXPECT_TRUE(torch::isfinite(r.grad).all().item<bool>());
  EXPECT_THROW(evaluate(a, discrete(0.0)), c10::Error);
  EXPECT_THROW(evaluate(a, discrete(1.0, 1.0)), c10::Error);
}

}  // namespace
}  // namespace stablebc::loss
