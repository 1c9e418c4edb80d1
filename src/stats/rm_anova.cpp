#include "stablebc/stats/rm_anova.h"

#include <boost/math/distributions/fisher_f.hpp>
#include <cmath>
#include <limits>

#include "stablebc/common/error.h"

namespace stablebc::stats {

double f_upper_tail(double f, double df1, double df2) {
  if (!(f > 0)) return 1.0;
  if (std::isinf(f)) return 0.0;
  return boost::math::cdf(boost::math::complement(boost::math::fisher_f_distribution<double>(df1, df2), f));
}

namespace {

FTest f_test(double ss, double df, double error_ss, double error_df) {
  FTest t{ss, df, error_ss, error_df, 0, 1};
  if (df <= 0 || error_df <= 0) return t;
  const double ms = ss / df, error_ms = error_ss / error_df;
  // A zero error (every subject shows exactly the same effect) gives F = inf
  // when there is an effect, else no evidence at all.
  const double tiny = 1e-12 * (std::abs(ss) + std::abs(error_ss) + 1e-300);
  if (error_ms <= tiny) {
    t.f = ms > tiny ? std::numeric_limits<double>::infinity() : 0.0;
  } else {
    t.f = ms / error_ms;
  }
  t.p = f_upper_tail(t.f, df, error_df);
  return t;
}

}  // namespace

RmAnova2 rm_anova_two_way(const std::vector<std::vector<std::vector<double>>>& y) {
  const size_t n = y.size();
  if (n < 2) throw InputError("repeated-measures ANOVA: need at least 2 subjects");
  const size_t a = y[0].size();
  if (a < 2) throw InputError("repeated-measures ANOVA: need at least 2 levels of factor A");
  const size_t b = y[0][0].size();
  if (b < 1) throw InputError("repeated-measures ANOVA: need at least 1 level of factor B");
  for (const auto& s : y) {
    if (s.size() != a) throw InputError("repeated-measures ANOVA: ragged table (levels of A)");
    for (const auto& row : s)
      if (row.size() != b) throw InputError("repeated-measures ANOVA: ragged table (levels of B)");
  }
  // Marginal means.
  double grand = 0;
  std::vector<double> m_s(n, 0), m_a(a, 0), m_b(b, 0);
  std::vector<std::vector<double>> m_ab(a, std::vector<double>(b, 0)), m_as(a, std::vector<double>(n, 0)),
      m_bs(b, std::vector<double>(n, 0));
  for (size_t s = 0; s < n; ++s)
    for (size_t i = 0; i < a; ++i)
      for (size_t j = 0; j < b; ++j) {
        const double v = y[s][i][j];
        grand += v, m_s[s] += v, m_a[i] += v, m_b[j] += v, m_ab[i][j] += v, m_as[i][s] += v, m_bs[j][s] += v;
      }
  const double N = static_cast<double>(n * a * b);
  grand /= N;
  for (auto& v : m_s) v /= static_cast<double>(a * b);
  for (auto& v : m_a) v /= static_cast<double>(n * b);
  for (auto& v : m_b) v /= static_cast<double>(n * a);
  for (auto& r : m_ab)
    for (auto& v : r) v /= static_cast<double>(n);
  for (auto& r : m_as)
    for (auto& v : r) v /= static_cast<double>(b);
  for (auto& r : m_bs)
    for (auto& v : r) v /= static_cast<double>(a);

  double ss_total = 0, ss_a = 0, ss_b = 0, ss_s = 0, ss_ab = 0, ss_as = 0, ss_bs = 0;
  for (size_t s = 0; s < n; ++s)
    for (size_t i = 0; i < a; ++i)
      for (size_t j = 0; j < b; ++j) ss_total += (y[s][i][j] - grand) * (y[s][i][j] - grand);
  for (size_t i = 0; i < a; ++i) ss_a += (m_a[i] - grand) * (m_a[i] - grand);
  ss_a *= static_cast<double>(n * b);
  for (size_t j = 0; j < b; ++j) ss_b += (m_b[j] - grand) * (m_b[j] - grand);
  ss_b *= static_cast<double>(n * a);
  for (size_t s = 0; s < n; ++s) ss_s += (m_s[s] - grand) * (m_s[s] - grand);
  ss_s *= static_cast<double>(a * b);
  for (size_t i = 0; i < a; ++i)
    for (size_t j = 0; j < b; ++j) {
      const double d = m_ab[i][j] - m_a[i] - m_b[j] + grand;
      ss_ab += d * d;
    }
  ss_ab *= static_cast<double>(n);
  for (size_t i = 0; i < a; ++i)
    for (size_t s = 0; s < n; ++s) {
      const double d = m_as[i][s] - m_a[i] - m_s[s] + grand;
      ss_as += d * d;
    }
  ss_as *= static_cast<double>(b);
  for (size_t j = 0; j < b; ++j)
    for (size_t s = 0; s < n; ++s) {
      const double d = m_bs[j][s] - m_b[j] - m_s[s] + grand;
      ss_bs += d * d;
    }
  ss_bs *= static_cast<double>(a);
  const double ss_abs = std::max(0.0, ss_total - ss_a - ss_b - ss_s - ss_ab - ss_as - ss_bs);

  const double da = static_cast<double>(a - 1), db = static_cast<double>(b - 1), dn = static_cast<double>(n - 1);
  RmAnova2 r;
  r.a = f_test(ss_a, da, ss_as, da * dn);
  if (b > 1) {
    r.b = f_test(ss_b, db, ss_bs, db * dn);
    r.ab = f_test(ss_ab, da * db, ss_abs, da * db * dn);
  }
  return r;
}

}  // namespace stablebc::stats
