#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "stablebc/loss/hurwitz.h"

namespace stablebc::loss {
namespace {

using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

double largest_real_part(const Matrix& a) {
  Eigen::EigenSolver<Matrix> solver(a, /*computeEigenvectors=*/false);
  double worst = -std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < a.rows(); ++i) worst = std::max(worst, solver.eigenvalues()[i].real());
  return worst;
}

bool certified(const Matrix& a) { return certainly_hurwitz(a.data(), a.rows()); }

TEST(Hurwitz, NeverCertifiesAMatrixWithAnUnstableOrMarginalEigenvalue) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  int64_t certified_count = 0, stable_count = 0;
  for (int64_t n : {1, 2, 3, 4, 6, 9}) {
    for (int trial = 0; trial < 2000; ++trial) {
      Matrix a(n, n);
      for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = normal(rng) * (trial % 3 == 0 ? 10.0 : 1.0);
      // shift the spectrum so that the largest real part lands anywhere in [-2, 2] (scaled)
      const double shift = largest_real_part(a) + (trial % 41 - 20) * 0.1;
      a -= shift * Matrix::Identity(n, n);
      const double worst = largest_real_part(a);
      const bool yes = certified(a);
      if (yes) {
        EXPECT_LT(worst, 0.0) << "n = " << n << ", trial " << trial << ": certified, yet Re = " << worst;
      }
      stable_count += worst < -1e-3;
      certified_count += yes;
    }
  }
  // The certificate is useful: it takes nearly all clearly stable matrices.
  EXPECT_GT(static_cast<double>(certified_count), 0.95 * static_cast<double>(stable_count));
}

TEST(Hurwitz, DecidesKnownCases) {
  Matrix stable = Matrix::Zero(6, 6);
  for (int i = 0; i < 6; ++i) stable(i, i) = -1.0 - i;
  EXPECT_TRUE(certified(stable));
  // the quadrotor's shape: positions integrate velocities, a stabilising feedback
  Matrix quad = Matrix::Zero(6, 6);
  for (int i = 0; i < 3; ++i) {
    quad(i, i + 3) = 1.0;
    quad(i + 3, i) = -2.0;
    quad(i + 3, i + 3) = -1.5;
  }
  EXPECT_TRUE(certified(quad));
  quad(3, 3) = 0.01;  // one axis now unstable (trace of its block > 0)
  EXPECT_FALSE(certified(quad));

  Matrix rotation(2, 2);
  rotation << 0.0, 1.0, -1.0, 0.0;  // eigenvalues +-i: on the axis
  EXPECT_FALSE(certified(rotation));
  EXPECT_FALSE(certified(Matrix::Zero(3, 3)));
  Matrix tiny = stable;
  tiny(0, 0) = -1e-13;  // an eigenvalue too close to 0 to trust
  EXPECT_FALSE(certified(tiny));
  Matrix bad = stable;
  bad(2, 3) = std::nan("");
  EXPECT_FALSE(certified(bad));
  EXPECT_FALSE(certainly_hurwitz(stable.data(), 0));
  EXPECT_FALSE(certainly_hurwitz(stable.data(), kMaxHurwitzOrder + 1));
}

// The companion matrix of prod_i (s - root_i), real roots: as non-normal as a
// closed loop of chained integrators gets.
Matrix companion(const std::vector<double>& roots) {
  const auto n = static_cast<Eigen::Index>(roots.size());
  std::vector<double> p{1.0};  // coefficients, highest power first
  for (double r : roots) {
    p.push_back(0.0);
    for (size_t k = p.size() - 1; k > 0; --k) p[k] -= r * p[k - 1];
  }
  Matrix a = Matrix::Zero(n, n);
  for (Eigen::Index i = 0; i + 1 < n; ++i) a(i, i + 1) = 1.0;
  for (Eigen::Index j = 0; j < n; ++j) a(n - 1, j) = -p[static_cast<size_t>(n - j)];
  return a;
}

TEST(Hurwitz, NeverCertifiesAnEigenvalueJustRightOfTheAxisInAnIllConditionedMatrix) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int64_t n : {3, 6, 10, 16}) {
    for (double delta : {1e-9, 1e-7, 1e-5, 1e-3}) {
      for (int trial = 0; trial < 50; ++trial) {
        // S D S^-1: D holds one eigenvalue at +delta (times the spectrum's
        // size), the others stable; S is an ill-conditioned upper triangle.
        Matrix d = Matrix::Zero(n, n), t = Matrix::Identity(n, n);
        for (Eigen::Index i = 0; i < n; ++i) d(i, i) = -0.1 - std::fabs(normal(rng));
        d(0, 0) = delta * 3.0;
        for (Eigen::Index i = 0; i < n; ++i)
          for (Eigen::Index j = i + 1; j < n; ++j) t(i, j) = normal(rng) * (trial % 2 ? 10.0 : 1.0);
        const Matrix a = t * d * t.inverse();
        EXPECT_FALSE(certified(a)) << "n = " << n << ", eigenvalue +" << delta << ", trial " << trial;
      }
      // A chain of integrators closed by feedback: roots at -1 except one at +delta.
      std::vector<double> roots(static_cast<size_t>(n), -1.0);
      roots[0] = delta;
      EXPECT_FALSE(certified(companion(roots))) << "companion, n = " << n << ", root +" << delta;
      for (size_t k = 0; k < roots.size(); ++k) roots[k] = -1.0 - 0.1 * static_cast<double>(k);
      roots[0] = delta;
      EXPECT_FALSE(certified(companion(roots))) << "companion, distinct roots, n = " << n;
    }
  }
  // The error bounds do not make the certificate useless on the quadrotor's size.
  std::vector<double> stable(6);
  for (size_t k = 0; k < stable.size(); ++k) stable[k] = -0.5 - 0.3 * static_cast<double>(k);
  EXPECT_TRUE(certified(companion(stable)));
}

}  // namespace
}  // namespace stablebc::loss
