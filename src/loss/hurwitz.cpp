#include "stablebc/loss/hurwitz.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

namespace stablebc::loss {
namespace {

// A Routh entry must exceed this (coefficients of the normalised matrix are
// O(1) to O(n^n); rounding in double is ~1e-13 of them): anything smaller is
// too close to the stability boundary to decide without eigenvalues.
constexpr double kMargin = 1e-9;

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
  // Only the first n * n entries of each buffer are used (row stride n).
  double b[kN * kN], buffer_a[kN * kN], buffer_b[kN * kN];
  double* m = buffer_a;
  double* next = buffer_b;
  for (int64_t i = 0; i < n * n; ++i) {
    b[i] = a[i] / scale;
    m[i] = 0;
  }
  // Faddeev-LeVerrier: M_1 = I, c_k = -tr(B M_k) / k, M_{k+1} = B M_k + c_k I.
  // p(s) = s^n + c_1 s^(n-1) + ... + c_n.
  std::array<double, kN + 1> c{};
  c[0] = 1;
  for (int64_t i = 0; i < n; ++i) m[i * n + i] = 1;
  for (int64_t k = 1; k <= n; ++k) {
    // next = B M_k
    for (int64_t i = 0; i < n; ++i)
      for (int64_t j = 0; j < n; ++j) {
        double sum = 0;
        for (int64_t l = 0; l < n; ++l) sum += b[i * n + l] * m[l * n + j];
        next[i * n + j] = sum;
      }
    double trace = 0;
    for (int64_t i = 0; i < n; ++i) trace += next[i * n + i];
    c[k] = -trace / static_cast<double>(k);
    if (!(c[k] > kMargin)) return false;  // a Hurwitz polynomial has positive coefficients
    std::swap(m, next);
    for (int64_t i = 0; i < n; ++i) m[i * n + i] += c[k];
  }
  // Routh array: row 0 = c0 c2 c4 ..., row 1 = c1 c3 c5 ...; each next row
  // r[j] = (prev[0] * prevprev[j+1] - prevprev[0] * prev[j+1]) / prev[0].
  constexpr int64_t kW = kN / 2 + 2;
  std::array<double, kW> upper{}, lower{}, row{};
  for (int64_t k = 0, j = 0; k <= n; k += 2, ++j) upper[j] = c[k];
  for (int64_t k = 1, j = 0; k <= n; k += 2, ++j) lower[j] = c[k];
  for (int64_t r = 2; r <= n; ++r) {
    row.fill(0);
    for (int64_t j = 0; j + 1 < kW; ++j)
      row[j] = (lower[0] * upper[j + 1] - upper[0] * lower[j + 1]) / lower[0];
    if (!(row[0] > kMargin)) return false;
    upper = lower;
    lower = row;
  }
  return true;
}

}  // namespace stablebc::loss
