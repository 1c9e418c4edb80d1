#include "stablebc/training/fused_adam.h"

#include <torch/torch.h>

#include <cmath>
#include <string>

namespace stablebc::training {
namespace {

bool fusable(const torch::Tensor& p, const torch::Tensor& grad) {
  const auto type = p.scalar_type();
  return (type == torch::kFloat32 || type == torch::kFloat64) && grad.scalar_type() == type &&
         grad.layout() == torch::kStrided && p.layout() == torch::kStrided && p.is_contiguous() &&
         grad.is_contiguous() && p.device().is_cpu();
}

// One parameter's update, in the operation order of torch::optim::Adam::step
// (LibTorch 1.13) with the fused multiply-adds its vectorised CPU kernels
// use: g += wd*p; m = (1-b1)*g + m*b1; v = ((1-b2)*g)*g + v*b2;
// denom = sqrt(v) / sqrt(bc2) + eps; p = p + ((-lr/bc1)*m) / denom. Scalars are
// rounded to the parameter's type first, as the tensor kernels do. The result
// is bit for bit torch::optim::Adam's where LibTorch runs its AVX2 or AVX-512
// kernels (tested on this machine); on a CPU without them torch's scalar
// kernel rounds without FMA and the two differ in the last bits.
template <typename T>
inline __attribute__((always_inline)) void update_body(T* __restrict p, const T* __restrict grad,
                                                       T* __restrict m, T* __restrict v, int64_t n, double beta1,
                                                       double beta2, double bc1, double bc2, double lr,
                                                       double eps, double weight_decay) {
  const T b1 = static_cast<T>(beta1), one_minus_b1 = static_cast<T>(1 - beta1);
  const T b2 = static_cast<T>(beta2), one_minus_b2 = static_cast<T>(1 - beta2);
  const T root_bc2 = static_cast<T>(std::sqrt(bc2));
  const T epsilon = static_cast<T>(eps), wd = static_cast<T>(weight_decay);
  const T step_size = static_cast<T>(-(lr / bc1));
  const bool decay = weight_decay != 0;
  for (int64_t i = 0; i < n; ++i) {
    const T g = decay ? std::fma(wd, p[i], grad[i]) : grad[i];
    m[i] = std::fma(one_minus_b1, g, m[i] * b1);
    v[i] = std::fma(one_minus_b2 * g, g, v[i] * b2);
    const T denom = std::sqrt(v[i]) / root_bc2 + epsilon;
    p[i] = p[i] + step_size * m[i] / denom;
  }
}

// Compiled twice on x86-64: for CPUs with FMA (vectorised, hardware fma) and
// for any other (std::fma in software: slower, the same numbers as the FMA
// clone); the loader picks. Non-template functions, as clang's
// multiversioning requires.
#if defined(__x86_64__)
#define STABLEBC_FMA_CLONES __attribute__((target_clones("fma", "default")))
#else
#define STABLEBC_FMA_CLONES
#endif

STABLEBC_FMA_CLONES void update(float* __restrict p, const float* __restrict grad, float* __restrict m,
                                float* __restrict v, int64_t n, double beta1, double beta2, double bc1, double bc2,
                                double lr, double eps, double weight_decay) {
  update_body(p, grad, m, v, n, beta1, beta2, bc1, bc2, lr, eps, weight_decay);
}

STABLEBC_FMA_CLONES void update(double* __restrict p, const double* __restrict grad, double* __restrict m,
                                double* __restrict v, int64_t n, double beta1, double beta2, double bc1,
                                double bc2, double lr, double eps, double weight_decay) {
  update_body(p, grad, m, v, n, beta1, beta2, bc1, bc2, lr, eps, weight_decay);
}

#undef STABLEBC_FMA_CLONES

}  // namespace

FusedAdam::FusedAdam(std::vector<torch::Tensor> params, torch::optim::AdamOptions options)
    : torch::optim::Adam(std::move(params), options) {}

torch::Tensor FusedAdam::step(LossClosure closure) {
  torch::NoGradGuard no_grad;
  torch::Tensor loss;
  if (closure != nullptr) {
    at::AutoGradMode enable_grad(true);
    loss = closure();
  }
  // Anything the single pass does not cover goes through Adam's own step,
  // for the whole call, so that the two never mix within one step.
  for (const auto& group : param_groups_) {
    const auto& options = static_cast<const torch::optim::AdamOptions&>(group.options());
    for (const auto& p : group.params()) {
      if (!p.grad().defined()) continue;
      if (options.amsgrad() || !fusable(p, p.grad())) {
        torch::optim::Adam::step();
        return loss;
      }
    }
  }
  for (auto& group : param_groups_) {
    const auto& options = static_cast<const torch::optim::AdamOptions&>(group.options());
    const double beta1 = std::get<0>(options.betas()), beta2 = std::get<1>(options.betas());
    for (auto& p : group.params()) {
      const auto& grad = p.grad();
      if (!grad.defined()) continue;
      // The state key torch::optim::Adam uses, so that save() and load() agree.
      const std::string key = c10::guts::to_string(p.unsafeGetTensorImpl());
      auto found = state_.find(key);
      if (found == state_.end()) {
        auto fresh = std::make_unique<torch::optim::AdamParamState>();
        fresh->step(0);
        fresh->exp_avg(torch::zeros_like(p, torch::MemoryFormat::Contiguous));
        fresh->exp_avg_sq(torch::zeros_like(p, torch::MemoryFormat::Contiguous));
        found = state_.emplace(key, std::move(fresh)).first;
      }
      auto& state = static_cast<torch::optim::AdamParamState&>(*found->second);
      if (!state.exp_avg().is_contiguous()) state.exp_avg(state.exp_avg().contiguous());
      if (!state.exp_avg_sq().is_contiguous()) state.exp_avg_sq(state.exp_avg_sq().contiguous());
      state.step(state.step() + 1);
      const double bc1 = 1 - std::pow(beta1, static_cast<double>(state.step()));
      const double bc2 = 1 - std::pow(beta2, static_cast<double>(state.step()));
      if (p.scalar_type() == torch::kFloat32)
        update(p.data_ptr<float>(), grad.data_ptr<float>(), state.exp_avg().data_ptr<float>(),
               state.exp_avg_sq().data_ptr<float>(), p.numel(), beta1, beta2, bc1, bc2, options.lr(),
               options.eps(), options.weight_decay());
      else
        update(p.data_ptr<double>(), grad.data_ptr<double>(), state.exp_avg().data_ptr<double>(),
               state.exp_avg_sq().data_ptr<double>(), p.numel(), beta1, beta2, bc1, bc2, options.lr(),
               options.eps(), options.weight_decay());
    }
  }
  return loss;
}

}  // namespace stablebc::training
