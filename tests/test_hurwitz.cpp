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
      if (yes) EXPECT_LT(worst, 0.0) << "n = " << n << ", trial " << trial << ": certified, yet Re = " << worst;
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

}  // namespace
}  // namespace stablebc::loss
