#include "stablebc/dynamics/quadrotor.h"

#include <torch/types.h>

#include "stablebc/dynamics/quadrotor_model.h"

namespace stablebc::dynamics {

torch::Tensor Quadrotor::f(const torch::Tensor& x, const torch::Tensor& u) const {
  TORCH_CHECK(x.size(-1) == 6 && u.size(-1) == 3,
              "Quadrotor: expected x [B, 6] and u [B, 3], got ", x.sizes(), " and ", u.sizes());
  using torch::indexing::Slice;
  auto v = x.index({Slice(), Slice(3, 6)});
  auto thrust = u.index({Slice(), 0});
  auto roll = u.index({Slice(), 1});
  auto pitch = u.index({Slice(), 2});
  const auto [ax, ay, az] =
      quadrotor_acceleration(thrust, roll, pitch, kGravity, [](const torch::Tensor& t) { return torch::tan(t); });
  auto a = torch::stack({ax, ay, az}, /*dim=*/1);
  return torch::cat({v, a}, /*dim=*/1);
}

}  // namespace stablebc::dynamics
