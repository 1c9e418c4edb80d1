#include "stablebc/loss/eigen_term.h"

#include <torch/torch.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <vector>

namespace stablebc::loss {
namespace {

// Screening of one sample, computed without gradient in plain C++ (the
// matrices are tiny; a few dozen tensor ops here would cost more than the
// eigendecomposition itself).
struct SampleScreen {
  bool finite = true;
  int64_t positive = 0;  // eigenvalues with Re > 0
  double gap = 0;        // smallest distance between two eigenvalues
  double scale = 1;      // 1 + largest |eig|
};

// 2x2 in closed form: eig = tr/2 +- sqrt(disc), disc = ((a - d)/2)^2 + bc.
SampleScreen screen_2x2(const double* m) {
  SampleScreen s;
  const double half_tr = 0.5 * (m[0] + m[3]);
  const double half_diff = 0.5 * (m[0] - m[3]);
  const double disc = half_diff * half_diff + m[1] * m[2];
  const double root = std::sqrt(std::fabs(disc));
  if (disc >= 0) {  // real pair half_tr +- root
    s.positive = (half_tr + root > 0) + (half_tr - root > 0);
    s.scale = 1.0 + std::fabs(half_tr) + root;
  } else {  // complex pair with real part half_tr
    s.positive = half_tr > 0 ? 2 : 0;
    s.scale = 1.0 + std::sqrt(half_tr * half_tr + root * root);
  }
  s.gap = 2.0 * root;
  return s;
}

SampleScreen screen_eigenvalues(const std::complex<double>* eig, int64_t n) {
  SampleScreen s;
  s.gap = std::numeric_limits<double>::infinity();
  double largest = 0;
  for (int64_t i = 0; i < n; ++i) {
    s.positive += eig[i].real() > 0;
    largest = std::max(largest, std::abs(eig[i]));
    for (int64_t j = i + 1; j < n; ++j) s.gap = std::min(s.gap, std::abs(eig[i] - eig[j]));
  }
  s.scale = 1.0 + largest;
  return s;
}

std::vector<SampleScreen> screen(const torch::Tensor& a) {
  torch::NoGradGuard no_grad;
  const int64_t batch = a.size(0), n = a.size(1);
  auto ad = a.detach().to(torch::kFloat64).contiguous();
  const double* p = ad.data_ptr<double>();
  std::vector<SampleScreen> out(static_cast<size_t>(batch));
  // Larger matrices: Eigen's real Schur (no eigenvectors) with one solver
  // reused for the batch; for these sizes several times cheaper than
  // LAPACK's geev through torch. The screen only classifies: the
  // differentiable eigenvalues still come from torch::linalg::eigvals.
  Eigen::EigenSolver<Eigen::MatrixXd> solver(static_cast<Eigen::Index>(n));
  Eigen::MatrixXd m(n, n);
  for (int64_t b = 0; b < batch; ++b) {
    const double* mb = p + b * n * n;
    out[b].finite = std::all_of(mb, mb + n * n, [](double v) { return std::isfinite(v); });
    if (!out[b].finite) continue;
    if (n == 2) {
      out[b] = screen_2x2(mb);
      continue;
    }
    m = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(mb, n, n);
    solver.compute(m, /*computeEigenvectors=*/false);
    if (solver.info() != Eigen::Success) {  // QR did not converge: treat like a non-finite sample
      out[b].finite = false;
      continue;
    }
    const auto& eig = solver.eigenvalues();
    out[b] = screen_eigenvalues(eig.data(), n);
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
  // Samples whose eigenvalues all have Re > 0 contribute sum_i Re eig_i = tr(A)
  // exactly: no eigendecomposition, and a gradient (the identity) that stays
  // finite however close the eigenvalues are. Only samples with eigenvalues on
  // both sides of the imaginary axis need the differentiable eigvals.
  std::vector<int64_t> mixed, all_unstable;
  const int64_t n = a.size(1);
  const auto screened = screen(a);
  for (int64_t b = 0; b < batch; ++b) {
    const auto& s = screened[b];
    if (!s.finite) {
      ++out.skipped_nonfinite;
      continue;
    }
    out.positive_eigs += s.positive;
    if (s.positive == 0) continue;
    ++out.unstable_samples;
    if (s.positive == n) all_unstable.push_back(b);
    else if (s.gap < tol * s.scale) ++out.skipped_defective;
    else mixed.push_back(b);
  }
  if (mixed.empty() && all_unstable.empty()) return out;

  // Selects rows of `a`; a view when every sample is selected, so that the
  // backward hook below never lands on the caller's tensor.
  auto rows_of = [&](std::vector<int64_t>& rows) {
    if (static_cast<int64_t>(rows.size()) == batch) return a.view(a.sizes());
    // cloned: the backward of index_select keeps the index beyond this call
    auto idx = torch::from_blob(rows.data(), {static_cast<int64_t>(rows.size())}, torch::kLong);
    return a.index_select(0, idx.clone());
  };
  torch::Tensor value;
  if (!all_unstable.empty())
    value = rows_of(all_unstable).diagonal(0, -2, -1).sum();
  if (!mixed.empty()) {
    auto mixed_a = rows_of(mixed);
    if (mixed_a.requires_grad()) {
      auto zeroed = out.zeroed_gradients;
      mixed_a.register_hook(
          [zeroed](torch::Tensor grad) { return zero_nonfinite_samples(grad, zeroed.get()); });
    }
    auto eig_part = torch::relu(torch::real(torch::linalg::eigvals(mixed_a))).sum();
    value = value.defined() ? value + eig_part : eig_part;
  }
  if (options.reduction == Reduction::kMean) value = value / static_cast<double>(batch);
  out.value = value;
  return out;
}

}  // namespace stablebc::loss
