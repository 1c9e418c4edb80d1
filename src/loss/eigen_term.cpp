#include "stablebc/loss/eigen_term.h"

#include <torch/torch.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include "stablebc/loss/hurwitz.h"

namespace stablebc::loss {
namespace {

// Screening of one sample, computed without gradient in plain C++ (the
// matrices are tiny; a few dozen tensor ops here would cost more than the
// eigendecomposition itself).
struct SampleScreen {
  bool finite = true;
  bool certified = false;  // decided by a certificate, without its eigenvalues
  bool direct = false;     // undecided, sent to eigvals unscreened (classified by its values)
  int64_t positive = 0;  // unstable eigenvalues (Re > 0, or |mu| beyond the radius)
  double gap = 0;        // smallest distance between two eigenvalues
  double scale = 1;      // 1 + largest |eig|
  double largest_imag = 0;  // largest |Im eig|
  bool one_sign = false;    // every real part of one sign
};

// Which eigenvalues count as unstable: Re > 0, or |mu| > radius (discrete).
struct Criterion {
  bool discrete = false;
  double radius = 1.0;
  bool unstable(const std::complex<double>& e) const { return discrete ? std::abs(e) > radius : e.real() > 0; }
};

SampleScreen screen_eigenvalues(const std::complex<double>* eig, int64_t n, const Criterion& c) {
  SampleScreen s;
  s.gap = std::numeric_limits<double>::infinity();
  double largest = 0;
  int64_t negative_real = 0;
  for (int64_t i = 0; i < n; ++i) {
    s.positive += c.unstable(eig[i]);
    largest = std::max(largest, std::abs(eig[i]));
    s.largest_imag = std::max(s.largest_imag, std::fabs(eig[i].imag()));
    negative_real += eig[i].real() < 0;
    for (int64_t j = i + 1; j < n; ++j) s.gap = std::min(s.gap, std::abs(eig[i] - eig[j]));
  }
  s.scale = 1.0 + largest;
  s.one_sign = negative_real == 0 || negative_real == n;
  return s;
}

// 2x2 in closed form: eig = tr/2 +- sqrt(disc), disc = ((a - d)/2)^2 + bc.
SampleScreen screen_2x2(const double* m, const Criterion& c) {
  const double half_tr = 0.5 * (m[0] + m[3]);
  const double half_diff = 0.5 * (m[0] - m[3]);
  const double disc = half_diff * half_diff + m[1] * m[2];
  const double root = std::sqrt(std::fabs(disc));
  std::complex<double> eig[2];
  if (disc >= 0) eig[0] = {half_tr + root, 0.0}, eig[1] = {half_tr - root, 0.0};
  else eig[0] = {half_tr, root}, eig[1] = {half_tr, -root};
  auto s = screen_eigenvalues(eig, 2, c);
  s.gap = 2.0 * root;
  return s;
}

// Certificates that decide a continuous-time sample without its eigenvalues,
// each exact in exact arithmetic and kept on the safe side of rounding:
//  - Gershgorin: every eigenvalue lies in a disc centred at a_ii of radius
//    sum_j!=i |a_ij| (rows; or columns, the discs of A^T); all discs left of
//    the imaginary axis: stable; all right of it: every eigenvalue unstable.
//  - The symmetric part H = (A + A^T) / 2 bounds the real parts (Bendixson):
//    lambda_min(H) <= Re eig(A) <= lambda_max(H). A Cholesky factorisation of
//    -H (of H) minus a margin above its rounding succeeding proves H negative
//    (positive) definite: stable (every eigenvalue unstable). About n^3 / 3
//    flops against the Schur form's 10 n^3 or more.
enum class Verdict { kUndecided, kStable, kAllUnstable };

Verdict gershgorin(const double* a, int64_t n) {
  bool rows_left = true, rows_right = true, cols_left = true, cols_right = true;
  for (int64_t i = 0; i < n; ++i) {
    double row = 0, col = 0;
    for (int64_t j = 0; j < n; ++j) {
      if (j == i) continue;
      row += std::fabs(a[i * n + j]);
      col += std::fabs(a[j * n + i]);
    }
    const double d = a[i * n + i];
    // A relative margin for the rounding of the sums (n terms).
    const double slack = 4.0 * static_cast<double>(n) * std::numeric_limits<double>::epsilon() * (std::fabs(d) + row);
    const double cslack = 4.0 * static_cast<double>(n) * std::numeric_limits<double>::epsilon() * (std::fabs(d) + col);
    rows_left = rows_left && d + row + slack < 0;
    rows_right = rows_right && d - row - slack > 0;
    cols_left = cols_left && d + col + cslack < 0;
    cols_right = cols_right && d - col - cslack > 0;
  }
  if (rows_left || cols_left) return Verdict::kStable;
  if (rows_right || cols_right) return Verdict::kAllUnstable;
  return Verdict::kUndecided;
}

// `h` and `shifted` are n x n work matrices, reused across a batch's samples.
Verdict symmetric_part(const double* a, int64_t n, Eigen::MatrixXd& h, Eigen::MatrixXd& shifted,
                       Eigen::LLT<Eigen::MatrixXd>& llt) {
  double largest = 0;
  for (int64_t i = 0; i < n; ++i)
    for (int64_t j = 0; j < n; ++j) {
      h(i, j) = 0.5 * (a[i * n + j] + a[j * n + i]);
      largest = std::max(largest, std::fabs(h(i, j)));
    }
  if (largest == 0) return Verdict::kUndecided;
  // Cholesky is backward stable: it succeeds on H + E, |E| <= c n eps |H|;
  // asking it to succeed on H minus a larger shift proves H itself definite.
  const double shift = 64.0 * static_cast<double>(n) * std::numeric_limits<double>::epsilon() * largest * static_cast<double>(n);
  for (const double sign : {-1.0, 1.0}) {
    shifted.noalias() = sign * h;
    shifted.diagonal().array() -= shift;
    llt.compute(shifted);
    if (llt.info() == Eigen::Success) return sign < 0 ? Verdict::kStable : Verdict::kAllUnstable;
  }
  return Verdict::kUndecided;
}

// `m` holds the matrices whose eigenvalues are classified (A, or I + dt A).
std::vector<SampleScreen> screen(const torch::Tensor& m_in, const Criterion& c, bool allow_unscreened = true) {
  torch::NoGradGuard no_grad;
  const int64_t batch = m_in.size(0), n = m_in.size(1);
  auto md = m_in.detach().to(torch::kFloat64).contiguous();
  const double* p = md.data_ptr<double>();
  std::vector<SampleScreen> out(static_cast<size_t>(batch));
  // Larger matrices: Eigen's real Schur (no eigenvectors) with one solver
  // reused for the batch; for these sizes several times cheaper than
  // LAPACK's geev through torch. The screen only classifies: the
  // differentiable eigenvalues still come from torch::linalg::eigvals.
  Eigen::EigenSolver<Eigen::MatrixXd> solver(static_cast<Eigen::Index>(n));
  Eigen::MatrixXd m(n, n), h(n, n), shifted(n, n);
  Eigen::LLT<Eigen::MatrixXd> llt(static_cast<Eigen::Index>(n));
  std::vector<int64_t> undecided;
  for (int64_t b = 0; b < batch; ++b) {
    const double* mb = p + b * n * n;
    out[b].finite = std::all_of(mb, mb + n * n, [](double v) { return std::isfinite(v); });
    if (!out[b].finite) continue;
    if (n == 2) {
      out[b] = screen_2x2(mb, c);
      continue;
    }
    if (!c.discrete) {
      // Certified stable: no unstable eigenvalue, no further part. Certified
      // all unstable: the trace is the term (eigen_term). Else the Routh test
      // (n <= 16, exact up to its rounding bound) and finally the Schur form.
      Verdict v = gershgorin(mb, n);
      if (v == Verdict::kUndecided) v = symmetric_part(mb, n, h, shifted, llt);
      if (v == Verdict::kUndecided && n <= kMaxHurwitzOrder && certainly_hurwitz(mb, n)) v = Verdict::kStable;
      if (v != Verdict::kUndecided) {
        out[b].certified = true;
        if (v == Verdict::kAllUnstable) {
          out[b].positive = n;
          out[b].gap = std::numeric_limits<double>::infinity();  // not needed: the trace route
        }
        continue;
      }
    }
    undecided.push_back(b);
  }
  // The undecided samples: a Schur form each (about a third of what the
  // differentiable eigvals costs) classifies them, so that only the mixed
  // ones reach eigvals. When nearly all are mixed (a freshly initialised
  // policy at robot sizes) that screen is pure overhead: beyond the paper's
  // sizes, the first kProbe are screened, and if at least 3 in 4 of them are
  // mixed the rest go to eigvals unscreened and are classified by the
  // eigenvalues it returns (eigen_term). The paper's sizes (n <= 6: the
  // intersection's 2, the quadrotor's 6) always screen, so that their runs
  // reproduce bit for bit.
  constexpr size_t kProbe = 16;
  constexpr int64_t kAlwaysScreenUpTo = 6;
  const bool may_skip = allow_unscreened && !c.discrete && n > kAlwaysScreenUpTo && undecided.size() > kProbe;
  size_t mixed_in_probe = 0;
  for (size_t k = 0; k < undecided.size(); ++k) {
    const int64_t b = undecided[k];
    if (may_skip && k == kProbe && 4 * mixed_in_probe >= 3 * kProbe) {
      for (size_t r = k; r < undecided.size(); ++r) out[undecided[r]].direct = true;
      break;
    }
    const double* mb = p + b * n * n;
    m = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(mb, n, n);
    solver.compute(m, /*computeEigenvectors=*/false);
    if (solver.info() != Eigen::Success) {  // QR did not converge: treat like a non-finite sample
      out[b].finite = false;
      continue;
    }
    const auto& eig = solver.eigenvalues();
    out[b] = screen_eigenvalues(eig.data(), n, c);
    mixed_in_probe += out[b].positive > 0 && out[b].positive < n;
  }
  return out;
}

template <typename T>
int64_t count_nonfinite_samples(const T* g, int64_t batch, int64_t per_sample, std::vector<char>& bad) {
  int64_t count = 0;
  for (int64_t b = 0; b < batch; ++b) {
    const T* m = g + b * per_sample;
    bad[b] = !std::all_of(m, m + per_sample, [](T v) { return std::isfinite(v); });
    count += bad[b];
  }
  return count;
}

}  // namespace

torch::Tensor zero_nonfinite_samples(const torch::Tensor& grad, int64_t* zeroed) {
  const int64_t batch = grad.size(0);
  if (batch == 0) return grad;
  auto g = grad.contiguous();
  const int64_t per_sample = g.numel() / batch;
  std::vector<char> bad(static_cast<size_t>(batch));
  int64_t count = 0;
  if (g.scalar_type() == torch::kFloat32)
    count = count_nonfinite_samples(g.data_ptr<float>(), batch, per_sample, bad);
  else if (g.scalar_type() == torch::kFloat64)
    count = count_nonfinite_samples(g.data_ptr<double>(), batch, per_sample, bad);
  else
    TORCH_CHECK(false, "zero_nonfinite_samples: expected float32 or float64, got ", g.scalar_type());
  if (count == 0) return grad;
  *zeroed += count;
  g = g.clone();
  for (int64_t b = 0; b < batch; ++b)
    if (bad[b]) g[b].zero_();
  return g;
}

EigenTerm eigen_term(const torch::Tensor& a, const EigenTermOptions& options) {
  TORCH_CHECK(a.dim() == 3 && a.size(1) == a.size(2) && a.size(1) > 0,
              "eigen_term: expected a batch of square matrices [B, n, n], got ", a.sizes());
  EigenTerm out;
  const int64_t batch = a.size(0);
  out.value = torch::zeros({}, a.options().requires_grad(false));
  if (batch == 0) return out;
  const double tol = options.defect_tol >= 0.0 ? options.defect_tol
                     : a.scalar_type() == torch::kFloat64 ? 1e-6
                                                          : 1e-3;
  const bool discrete = options.stability == Stability::kDiscrete;
  if (discrete && !(options.dt > 0 && std::isfinite(options.dt)))
    TORCH_CHECK(false, "eigen_term: the discrete criterion needs a positive dt, got ", options.dt);
  if (discrete && !(options.margin >= 0 && options.margin < 1))
    TORCH_CHECK(false, "eigen_term: the discrete criterion needs a margin in [0, 1), got ", options.margin);
  const Criterion criterion{discrete, 1.0 - options.margin};
  const int64_t n = a.size(1);
  // The matrices whose eigenvalues are tested: A, or the one-step map I + dt A.
  const auto m = discrete ? torch::eye(n, a.options().requires_grad(false)) + options.dt * a : a;
  // Continuous: samples whose eigenvalues all have Re > 0 contribute
  // sum_i Re eig_i = tr(A) exactly: no eigendecomposition, and a gradient (the
  // identity) that stays finite however close the eigenvalues are. Only samples
  // with eigenvalues on both sides of the imaginary axis need the
  // differentiable eigvals. Discrete: |mu| is not linear in M, so every
  // unstable sample needs eigvals, except the (nearly) coincident real
  // eigenvalues of one sign, whose |mu| sum to |tr M|.
  std::vector<int64_t> mixed, by_trace;
  auto screened = screen(m, criterion);
  // Unscreened samples: eigvals first (with its graph), then classified by its values.
  torch::Tensor direct_eig;
  std::vector<int64_t> direct;
  for (int64_t b = 0; b < batch; ++b)
    if (screened[b].direct) direct.push_back(b);
  if (!direct.empty()) {
    auto idx = torch::from_blob(direct.data(), {static_cast<int64_t>(direct.size())}, torch::kLong).clone();
    auto direct_m = m.index_select(0, idx);
    if (direct_m.requires_grad()) {
      auto zeroed = out.zeroed_gradients;
      direct_m.register_hook(
          [zeroed](torch::Tensor grad) { return zero_nonfinite_samples(grad, zeroed.get()); });
    }
    try {
      direct_eig = torch::linalg::eigvals(direct_m);
    } catch (const c10::Error&) {
      // LAPACK did not converge on one of them: screen them all after all
      // (Eigen's QR marks the one that fails as non-finite, as before).
      direct.clear();
      screened = screen(m, criterion, /*allow_unscreened=*/false);
    }
  }
  if (!direct.empty()) {
    const auto values = direct_eig.detach().to(torch::kComplexDouble).contiguous();
    const auto* e = reinterpret_cast<const std::complex<double>*>(values.data_ptr<c10::complex<double>>());
    for (size_t k = 0; k < direct.size(); ++k) {
      const bool finite = std::all_of(e + k * n, e + (k + 1) * n,
                                      [](const std::complex<double>& z) { return std::isfinite(z.real()) && std::isfinite(z.imag()); });
      auto& sample = screened[direct[k]];
      sample = finite ? screen_eigenvalues(e + k * n, n, criterion) : SampleScreen{};
      sample.finite = finite;
      sample.direct = true;
    }
  }
  std::vector<double> direct_weight(direct.size(), 0.0);  // 1: its eigenvalues count (a mixed sample)
  for (int64_t b = 0; b < batch; ++b) {
    const auto& s = screened[b];
    if (!s.finite) {
      ++out.skipped_nonfinite;
      continue;
    }
    out.positive_eigs += s.positive;
    out.certified_samples += s.certified;
    if (s.positive == 0) continue;
    ++out.unstable_samples;
    const bool defective = s.gap < tol * s.scale;
    if (!discrete && s.positive == n) by_trace.push_back(b);
    else if (discrete && defective && s.positive == n && s.one_sign && s.largest_imag < tol * s.scale)
      by_trace.push_back(b);
    else if (defective) ++out.skipped_defective;
    else if (s.direct) direct_weight[static_cast<size_t>(std::lower_bound(direct.begin(), direct.end(), b) - direct.begin())] = 1.0;
    else mixed.push_back(b);
  }
  const bool direct_counts = std::any_of(direct_weight.begin(), direct_weight.end(), [](double w) { return w > 0; });
  out.eigvals_samples = static_cast<int64_t>(direct.size());
  if (mixed.empty() && by_trace.empty() && !direct_counts) return out;

  // Selects rows of `m`; a view when every sample is selected, so that the
  // backward hook below never lands on the caller's tensor.
  auto rows_of = [&](std::vector<int64_t>& rows) {
    if (static_cast<int64_t>(rows.size()) == batch) return m.view(m.sizes());
    // cloned: the backward of index_select keeps the index beyond this call
    auto idx = torch::from_blob(rows.data(), {static_cast<int64_t>(rows.size())}, torch::kLong);
    return m.index_select(0, idx.clone());
  };
  torch::Tensor value;
  if (!by_trace.empty()) {
    auto trace = rows_of(by_trace).diagonal(0, -2, -1).sum(-1);
    value = discrete ? (trace.abs() - static_cast<double>(n) * criterion.radius).sum() : trace.sum();
  }
  if (!mixed.empty()) {
    auto mixed_m = rows_of(mixed);
    if (mixed_m.requires_grad()) {
      auto zeroed = out.zeroed_gradients;
      mixed_m.register_hook(
          [zeroed](torch::Tensor grad) { return zero_nonfinite_samples(grad, zeroed.get()); });
    }
    out.eigvals_samples += static_cast<int64_t>(mixed.size());
    const auto eig = torch::linalg::eigvals(mixed_m);
    auto eig_part = discrete ? torch::relu(torch::abs(eig) - criterion.radius).sum()
                             : torch::relu(torch::real(eig)).sum();
    value = value.defined() ? value + eig_part : eig_part;
  }
  if (direct_counts) {
    // Continuous only (the screen never skips for the discrete criterion).
    // Only the counted rows (a product with a 0/1 weight would turn a
    // non-finite row's NaN into the value).
    std::vector<int64_t> counted;
    for (size_t k = 0; k < direct_weight.size(); ++k)
      if (direct_weight[k] > 0) counted.push_back(static_cast<int64_t>(k));
    auto rows = torch::from_blob(counted.data(), {static_cast<int64_t>(counted.size())}, torch::kLong).clone();
    auto direct_part = torch::relu(torch::real(direct_eig.index_select(0, rows))).sum();
    value = value.defined() ? value + direct_part : direct_part;
  }
  if (options.reduction == Reduction::kMean) value = value / static_cast<double>(batch);
  out.value = value;
  return out;
}

}  // namespace stablebc::loss
