#include "stablebc/loss/hurwitz.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

namespace stablebc::loss {
namespace {

// Unit roundoff of double, and gamma_n = n u / (1 - n u), the relative error
// bound of an n-term dot product (Higham, Accuracy and Stability, 3.1).
constexpr double kU = 0.5 * 2.220446049250313e-16;
double gamma(int64_t n) { return static_cast<double>(n) * kU / (1 - static_cast<double>(n) * kU); }

// A computed quantity is trusted as positive only when it exceeds its running
// error bound by this factor (the bounds are first order in u).
constexpr double kSafety = 4;

}  // namespace

bool certainly_hurwitz(const double* a, int64_t n) {
  if (n < 1 || n > kMaxHurwitzOrder) return false;
  double scale = 0;
  for (int64_t i = 0; i < n * n; ++i) {
    if (!std::isfinite(a[i])) return false;
    scale = std::max(scale, std::fabs(a[i]));
  }
  if (scale == 0) return false;  // all eigenvalues 0: on the boundary
  constexpr int64_t kN = kMaxHurwitzOrder;
  // Only the first n * n entries of each buffer are used (row stride n). Next
  // to each computed M_k runs a bound on its error, e (entrywise), so that a
  // coefficient or Routh entry is trusted only when it is far above its own
  // rounding, however badly the matrix is conditioned.
  double b[kN * kN], abs_b[kN * kN], buffer_a[kN * kN], buffer_b[kN * kN], error_a[kN * kN], error_b[kN * kN];
  double* m = buffer_a;
  double* next = buffer_b;
  double* e = error_a;
  double* next_e = error_b;
  for (int64_t i = 0; i < n * n; ++i) {
    b[i] = a[i] / scale;
    abs_b[i] = std::fabs(b[i]);
    m[i] = 0;
    e[i] = 0;
  }
  const double g = gamma(n) + kU;  // the product's rounding and b's own
  // Faddeev-LeVerrier: M_1 = I, c_k = -tr(B M_k) / k, M_{k+1} = B M_k + c_k I.
  // p(s) = s^n + c_1 s^(n-1) + ... + c_n.
  std::array<double, kN + 1> c{}, ec{};
  c[0] = 1;
  for (int64_t i = 0; i < n; ++i) m[i * n + i] = 1;
  for (int64_t k = 1; k <= n; ++k) {
    // next = B M_k; its error: |B| e + g |B| |M_k|.
    for (int64_t i = 0; i < n; ++i)
      for (int64_t j = 0; j < n; ++j) {
        double sum = 0, err = 0;
        for (int64_t l = 0; l < n; ++l) {
          sum += b[i * n + l] * m[l * n + j];
          err += abs_b[i * n + l] * (e[l * n + j] + g * std::fabs(m[l * n + j]));
        }
        next[i * n + j] = sum;
        next_e[i * n + j] = err;
      }
    double trace = 0, trace_abs = 0, trace_err = 0;
    for (int64_t i = 0; i < n; ++i) {
      trace += next[i * n + i];
      trace_abs += std::fabs(next[i * n + i]);
      trace_err += next_e[i * n + i];
    }
    c[k] = -trace / static_cast<double>(k);
    ec[k] = (trace_err + gamma(n) * trace_abs) / static_cast<double>(k) + kU * std::fabs(c[k]);
    // A Hurwitz polynomial has positive coefficients.
    if (!(c[k] > kSafety * ec[k]) || !std::isfinite(c[k])) return false;
    std::swap(m, next);
    std::swap(e, next_e);
    for (int64_t i = 0; i < n; ++i) {
      m[i * n + i] += c[k];
      e[i * n + i] += ec[k] + kU * std::fabs(m[i * n + i]);
    }
  }
  // Routh array: row 0 = c0 c2 c4 ..., row 1 = c1 c3 c5 ...; each next row
  // r[j] = upper[j+1] - q lower[j+1] with q = upper[0] / lower[0], and with it
  // its error bound (lower[0] is already known to exceed its own).
  constexpr int64_t kW = kN / 2 + 2;
  std::array<double, kW> upper{}, lower{}, row{}, upper_e{}, lower_e{}, row_e{};
  for (int64_t k = 0, j = 0; k <= n; k += 2, ++j) upper[j] = c[k], upper_e[j] = ec[k];
  for (int64_t k = 1, j = 0; k <= n; k += 2, ++j) lower[j] = c[k], lower_e[j] = ec[k];
  for (int64_t r = 2; r <= n; ++r) {
    row.fill(0);
    row_e.fill(0);
    const double q = upper[0] / lower[0];
    const double q_e = (upper_e[0] + std::fabs(q) * lower_e[0]) / (lower[0] - lower_e[0]) + kU * std::fabs(q);
    for (int64_t j = 0; j + 1 < kW; ++j) {
      const double ql = q * lower[j + 1];
      row[j] = upper[j + 1] - ql;
      row_e[j] = upper_e[j + 1] + std::fabs(q) * lower_e[j + 1] + std::fabs(lower[j + 1]) * q_e +
                 kU * (std::fabs(upper[j + 1]) + 2 * std::fabs(ql));
    }
    if (!(row[0] > kSafety * row_e[0]) || !std::isfinite(row[0])) return false;
    upper = lower, upper_e = lower_e;
    lower = row, lower_e = row_e;
  }
  return true;
}

}  // namespace stablebc::loss
