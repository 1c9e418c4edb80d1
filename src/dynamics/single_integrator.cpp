#include "stablebc/dynamics/single_integrator.h"

#include <torch/types.h>

namespace stablebc::dynamics {

SingleIntegrator::SingleIntegrator(int64_t dim) : dim_(dim) {
  TORCH_CHECK(dim > 0, "SingleIntegrator: dimension must be positive, got ", dim);
}

torch::Tensor SingleIntegrator::f(const torch::Tensor& x, const torch::Tensor& u) const {
  TORCH_CHECK(u.size(-1) == dim_, "SingleIntegrator: expected u of width ", dim_, ", got ",
              u.sizes());
  return u;
}

}  // namespace stablebc::dynamics
