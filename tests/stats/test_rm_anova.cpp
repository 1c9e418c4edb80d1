// The repeated-measures ANOVA against textbook facts: F-table critical
// values, and the identities F = t^2 that tie a two-level within-subject
// effect to the paired t-test on the subjects' means.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "stablebc/common/error.h"
#include "stablebc/stats/rm_anova.h"
#include "stablebc/stats/summary.h"

namespace stablebc {
namespace {

TEST(FDistribution, MatchesTheFTableAtFivePercent) {
  // Critical values of F at alpha = 0.05 from the standard F table.
  EXPECT_NEAR(stats::f_upper_tail(5.117, 1, 9), 0.05, 2e-4);
  EXPECT_NEAR(stats::f_upper_tail(3.555, 2, 18), 0.05, 2e-4);
  EXPECT_NEAR(stats::f_upper_tail(7.709, 1, 4), 0.05, 2e-4);
  EXPECT_NEAR(stats::f_upper_tail(4.459, 2, 8), 0.05, 2e-4);
  // ... and at alpha = 0.01.
  EXPECT_NEAR(stats::f_upper_tail(10.56, 1, 9), 0.01, 1e-4);
  EXPECT_DOUBLE_EQ(stats::f_upper_tail(0.0, 1, 9), 1.0);
  EXPECT_DOUBLE_EQ(stats::f_upper_tail(INFINITY, 1, 9), 0.0);
  // The paper's reported effects are far past p = 0.05.
  EXPECT_LT(stats::f_upper_tail(19.03, 1, 9), 0.002);
  EXPECT_LT(stats::f_upper_tail(50.79, 2, 18), 1e-7);
}

// y[s][algorithm][amount]: 6 subjects, 2 x 2.
std::vector<std::vector<std::vector<double>>> two_by_two() {
  return {{{3, 5}, {6, 9}}, {{2, 6}, {4, 8}}, {{4, 4}, {7, 11}},
          {{1, 5}, {5, 6}}, {{3, 7}, {6, 12}}, {{2, 3}, {3, 7}}};
}

TEST(RmAnova, TwoLevelEffectsAreSquaredPairedTTests) {
  const auto y = two_by_two();
  const auto r = stats::rm_anova_two_way(y);
  std::vector<double> a1, a2, b1, b2, d1, d2;
  for (const auto& s : y) {
    a1.push_back((s[0][0] + s[0][1]) / 2), a2.push_back((s[1][0] + s[1][1]) / 2);
    b1.push_back((s[0][0] + s[1][0]) / 2), b2.push_back((s[0][1] + s[1][1]) / 2);
    d1.push_back(s[0][0] - s[0][1]), d2.push_back(s[1][0] - s[1][1]);  // interaction: a difference of differences
  }
  const auto ta = stats::paired_t_test(a1, a2), tb = stats::paired_t_test(b1, b2), tab = stats::paired_t_test(d1, d2);
  EXPECT_NEAR(r.a.f, ta.t * ta.t, 1e-9);
  EXPECT_NEAR(r.a.p, ta.p, 1e-9);
  EXPECT_NEAR(r.b.f, tb.t * tb.t, 1e-9);
  EXPECT_NEAR(r.b.p, tb.p, 1e-9);
  EXPECT_NEAR(r.ab.f, tab.t * tab.t, 1e-9);
  EXPECT_NEAR(r.ab.p, tab.p, 1e-9);
  EXPECT_DOUBLE_EQ(r.a.df, 1);
  EXPECT_DOUBLE_EQ(r.a.error_df, 5);
}

TEST(RmAnova, HandWorkedTwoByThreeExample) {
  // 3 subjects x 2 algorithms x 3 amounts. By hand: grand mean 5; algorithm
  // means 4 and 6 -> SS_A = 9 * 2 = 18; amount means 3, 5, 7 -> SS_B = 6 * 8 = 48;
  // subjects differ by -1, 0, +1 -> SS_S = 6 * 2 = 12, and nothing else
  // varies except the noise e = +-1 placed so that it only enters A x B x S.
  std::vector<std::vector<std::vector<double>>> y(3);
  const double e[3][2][3] = {{{1, -1, 0}, {-1, 1, 0}}, {{-1, 1, 0}, {1, -1, 0}}, {{0, 0, 0}, {0, 0, 0}}};
  for (int s = 0; s < 3; ++s)
    for (int i = 0; i < 2; ++i) {
      std::vector<double> row;
      for (int j = 0; j < 3; ++j) row.push_back(5 + (i == 0 ? -1 : 1) + (j - 1) * 2 + (s - 1) + e[s][i][j]);
      y[static_cast<size_t>(s)].push_back(row);
    }
  const auto r = stats::rm_anova_two_way(y);
  EXPECT_NEAR(r.a.ss, 18, 1e-9);
  EXPECT_NEAR(r.b.ss, 48, 1e-9);
  EXPECT_NEAR(r.ab.ss, 0, 1e-9);
  EXPECT_NEAR(r.ab.error_ss, 8, 1e-9);  // sum of e^2
  EXPECT_DOUBLE_EQ(r.ab.error_df, 4);
  // No A x S or B x S variation: A and B are exact (F infinite, p 0).
  EXPECT_TRUE(std::isinf(r.a.f));
  EXPECT_DOUBLE_EQ(r.a.p, 0.0);
  EXPECT_DOUBLE_EQ(r.ab.f, 0.0);
  EXPECT_DOUBLE_EQ(r.ab.p, 1.0);
}

TEST(RmAnova, RefusesRaggedTables) {
  EXPECT_THROW(stats::rm_anova_two_way({{{1, 2}, {3, 4}}}), InputError);  // one subject
  EXPECT_THROW(stats::rm_anova_two_way({{{1, 2}, {3, 4}}, {{1, 2}, {3}}}), InputError);
}

}  // namespace
}  // namespace stablebc
