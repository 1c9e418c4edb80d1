#pragma once
/// \file
/// Repeated-measures ANOVA with two within-subject factors (the paper's
/// algorithm x data amount, players as subjects): each effect is tested
/// against its own interaction with the subjects, as textbooks do for fully
/// within-subject designs. No sphericity correction (the paper reports none).
#include <string>
#include <vector>

namespace stablebc::stats {

struct FTest {
  double ss = 0, df = 0;          ///< sum of squares and degrees of freedom of the effect
  double error_ss = 0, error_df = 0;
  double f = 0, p = 1;            ///< F statistic and its upper-tail p-value
};

struct RmAnova2 {
  FTest a, b, ab;  ///< factor A, factor B, their interaction
};

/// y[s][i][j]: subject s, level i of A, level j of B (all sizes equal; at
/// least 2 subjects and 2 levels of A; B may have 1 level, then b and ab are
/// empty). Throws InputError for a ragged table.
RmAnova2 rm_anova_two_way(const std::vector<std::vector<std::vector<double>>>& y);

/// Upper-tail probability of the F distribution, P(F(df1, df2) > f); 1 for f <= 0.
double f_upper_tail(double f, double df1, double df2);

}  // namespace stablebc::stats
