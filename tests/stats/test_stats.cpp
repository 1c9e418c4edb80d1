#include <gtest/gtest.h>

#include <cmath>

#include "stablebc/common/error.h"
#include "stablebc/stats/summary.h"

namespace stablebc::stats {
namespace {

TEST(Stats, MeanAndSem) {
  EXPECT_DOUBLE_EQ(mean({1, 2, 3, 4}), 2.5);
  // sample sd of 1..4 is sqrt(5/3); SEM = sd / 2
  EXPECT_NEAR(sem({1, 2, 3, 4}), std::sqrt(5.0 / 3.0) / 2.0, 1e-15);
  EXPECT_EQ(sem({7}), 0.0);
}

TEST(Stats, PairedTTestMatchesClosedFormForTwoDegreesOfFreedom) {
  // Differences 1, 2, 6: mean 3, sd sqrt(7), t = 3 / (sqrt(7) / sqrt(3)).
  // With df = 2 the t distribution has P(|T| > t) = 1 - t / sqrt(t^2 + 2).
  const auto r = paired_t_test({11, 12, 16}, {10, 10, 10});
  const double t = 3.0 / (std::sqrt(7.0) / std::sqrt(3.0));
  EXPECT_NEAR(r.t, t, 1e-12);
  EXPECT_EQ(r.df, 2.0);
  EXPECT_NEAR(r.mean_diff, 3.0, 1e-12);
  EXPECT_NEAR(r.p, 1.0 - t / std::sqrt(t * t + 2.0), 1e-12);
}

TEST(Stats, PairedTTestTextbookExample) {
  // Student's sleep data (Cushny and Peebles; R's t.test(extra ~ group, paired = TRUE)):
  // t = -4.0621, df = 9, p-value = 0.002833.
  const std::vector<double> g1 = {0.7, -1.6, -0.2, -1.2, -0.1, 3.4, 3.7, 0.8, 0.0, 2.0};
  const std::vector<double> g2 = {1.9, 0.8, 1.1, 0.1, -0.1, 4.4, 5.5, 1.6, 4.6, 3.4};
  const auto r = paired_t_test(g1, g2);
  EXPECT_NEAR(r.t, -4.0621, 1e-4);
  EXPECT_EQ(r.df, 9.0);
  EXPECT_NEAR(r.p, 0.002833, 1e-6);
}

TEST(Stats, DegenerateDifferences) {
  EXPECT_EQ(paired_t_test({1, 2}, {1, 2}).p, 1.0);
  EXPECT_EQ(paired_t_test({2, 3}, {1, 2}).p, 0.0);
  EXPECT_THROW(paired_t_test({1}, {2}), InputError);
}

}  // namespace
}  // namespace stablebc::stats
