#include "src/loss/eigen_term.h"

#include <torch/torch.h>

#include <limits>

namespace stablebc::loss {
namespace {

// Per-sample screening quantities, computed without gradient.
struct Screen {
  torch::Tensor positive;  // [B] long: eigenvalues with Re > 0
  torch::Tensor gap;       // [B] smallest distance between two eigenvalues
  torch::Tensor scale;     // [B] 1 + largest |eig|
};

// 2x2 in closed form: eig = tr/2 +- sqrt(disc), disc = ((a-d)/2)^2 + bc.
Screen screen_2x2(const torch::Tensor& a) {
  using torch::indexing::Slice;
  auto a00 = a.select(1, 0).select(1, 0), a01 = a.select(1, 0).select(1, 1);
  auto a10 = a.select(1, 1).select(1, 0), a11 = a.select(1, 1).select(1, 1);
  auto half_tr = 0.5 * (a00 + a11);
  auto half_diff = 0.5 * (a00 - a11);
  auto disc = half_diff * half_diff + a01 * a10;
  auto root = disc.abs().sqrt();
  auto real_pair = disc >= 0;
  // Real pair: half_tr +- root; complex pair: both have real part half_tr.
  auto hi = torch::where(real_pair, half_tr + root, half_tr);
  auto lo = torch::where(real_pair, half_tr - root, half_tr);
  auto positive = (hi > 0).to(torch::kLong) + (lo > 0).to(torch::kLong);
  auto modulus = torch::where(real_pair, half_tr.abs() + root, (half_tr * half_tr + disc.abs()).sqrt());
  return {positive, 2.0 * root, 1.0 + modulus};
}

Screen screen_general(const torch::Tensor& a) {
  auto eig = torch::linalg::eigvals(a);  // complex [B, n]
  auto re = torch::real(eig);
  auto positive = (re > 0).sum(-1);
  const int64_t n = a.size(1);
  auto diff = (eig.unsqueeze(2) - eig.unsqueeze(1)).abs();  // [B, n, n]
  auto inf = std::numeric_limits<double>::infinity();
  diff = diff + torch::diag(torch::full({n}, inf, diff.options()));
  auto gap = diff.flatten(1).amin(1);
  return {positive, gap, 1.0 + eig.abs().amax(-1)};
}

}  // namespace

torch::Tensor zero_nonfinite_samples(const torch::Tensor& grad, int64_t* zeroed) {
  auto finite = torch::isfinite(grad).flatten(1).all(1);
  const int64_t bad = finite.numel() - finite.sum().item<int64_t>();
  if (bad == 0) return grad;
  *zeroed += bad;
  return torch::where(finite.view({-1, 1, 1}), grad, torch::zeros({}, grad.options()));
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
  torch::Tensor keep;
  {
    torch::NoGradGuard no_grad;
    auto ad = a.detach();
    auto finite = torch::isfinite(ad).flatten(1).all(1);
    // eigvals on a NaN input can crash LAPACK: screen a copy with those samples zeroed.
    auto safe = torch::where(finite.view({batch, 1, 1}), ad, torch::zeros({}, ad.options()));
    const Screen s = a.size(1) == 2 ? screen_2x2(safe) : screen_general(safe);
    auto unstable = finite & (s.positive > 0);
    auto defective = unstable & (s.gap < tol * s.scale);
    keep = unstable & defective.logical_not();
    auto counts = torch::stack({torch::where(finite, s.positive, torch::zeros_like(s.positive)).sum(),
                                unstable.sum(), finite.logical_not().sum(), defective.sum()})
                      .to(torch::kLong)
                      .contiguous();
    const int64_t* c = counts.data_ptr<int64_t>();
    out.positive_eigs = c[0];
    out.unstable_samples = c[1];
    out.skipped_nonfinite = c[2];
    out.skipped_defective = c[3];
  }
  if (out.unstable_samples - out.skipped_defective == 0) return out;

  auto rows = keep.nonzero().squeeze(1);
  auto unstable_a = a.index_select(0, rows);
  if (unstable_a.requires_grad()) {
    auto zeroed = out.zeroed_gradients;
    unstable_a.register_hook(
        [zeroed](torch::Tensor grad) { return zero_nonfinite_samples(grad, zeroed.get()); });
  }
  auto value = torch::relu(torch::real(torch::linalg::eigvals(unstable_a))).sum();
  if (options.reduction == Reduction::kMean) value = value / static_cast<double>(batch);
  out.value = value;
  return out;
}

}  // namespace stablebc::loss
