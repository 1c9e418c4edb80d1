#pragma once
/// \file
/// Descriptive statistics and the paired t-test used to compare algorithms
/// over repetitions (the same data and test starts for both members of a pair).
#include <cstdint>
#include <vector>

namespace stablebc::stats {

double mean(const std::vector<double>& v);
/// Standard error of the mean: sample standard deviation (n - 1) / sqrt(n); 0 for n < 2.
double sem(const std::vector<double>& v);

/// Wilson score interval of a binomial proportion (successes of n trials) at
/// confidence 1 - alpha; [0, 1] for n = 0.
struct Interval {
  double low = 0, high = 1;
};
Interval wilson_interval(int64_t successes, int64_t n, double alpha = 0.05);

struct TTest {
  double t = 0;         ///< statistic
  double df = 0;        ///< degrees of freedom
  double p = 1;         ///< two-sided p-value
  double mean_diff = 0; ///< mean of a - b
};

/// Paired two-sided t-test of a against b (same length >= 2). A zero spread of
/// the differences gives t = +-inf and p = 0 when the mean differs, else t = 0, p = 1.
TTest paired_t_test(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace stablebc::stats
