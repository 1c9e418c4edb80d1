#include "stablebc/dynamics/quadrotor.h"

#include <torch/torch.h>

namespace stablebc::dynamics {

torch::Tensor Quadrotor::f(const torch::Tensor& x, const torch::Tensor& u) const {
  TORCH_CHECK(x.size(-1) == 6 && u.size(-1) == 3,
              "Quadrotor: expected x [B, 6] and u [B, 3], got ", x.sizes(), " and ", u.sizes());
  using torch::indexing::Slice;
  auto v = x.index({Slice(), Slice(3, 6)});
  auto thrust = u.index({Slice(), 0});
  auto roll = u.index({Slice(), 1});
  auto pitch = u.index({Slice(), 2});
  auto a = torch::stack({kGravity * torch::tan(pitch), -kGravity * torch::tan(roll),
                         thrust - kGravity},
                        /*dim=*/1);
  return torch::cat({v, a}, /*dim=*/1);
}

}  // namespace stablebc::dynamics
