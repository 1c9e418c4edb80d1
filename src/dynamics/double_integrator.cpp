#include "stablebc/dynamics/double_integrator.h"

#include <torch/torch.h>

#include "stablebc/common/error.h"

namespace stablebc::dynamics {

DoubleIntegrator::DoubleIntegrator(int64_t dim) : m_(dim / 2) {
  if (dim < 2 || dim % 2 != 0)
    throw InputError("double_integrator: the state is (positions, velocities), so its size must be even and "
                     "positive, got " + std::to_string(dim));
}

torch::Tensor DoubleIntegrator::f(const torch::Tensor& x, const torch::Tensor& u) const {
  TORCH_CHECK(x.size(-1) == 2 * m_ && u.size(-1) == m_, "DoubleIntegrator: expected x of width ", 2 * m_,
              " and u of width ", m_, ", got ", x.sizes(), " and ", u.sizes());
  return torch::cat({x.narrow(-1, m_, m_), u}, /*dim=*/-1);
}

}  // namespace stablebc::dynamics
