#pragma once
/// \file
/// The quadrotor of spec section 2: x = (p, v), u = (thrust, roll, pitch),
///   p_dot = v, v_x_dot = a_g tan(pitch), v_y_dot = -a_g tan(roll), v_z_dot = thrust - a_g.
#include "stablebc/dynamics/dynamics.h"

namespace stablebc::dynamics {

constexpr double kGravity = 9.81;  ///< a_g, m/s^2

class Quadrotor final : public Dynamics {
 public:
  std::string name() const override { return "quadrotor"; }
  int64_t nx() const override { return 6; }
  int64_t nu() const override { return 3; }
  torch::Tensor f(const torch::Tensor& x, const torch::Tensor& u) const override;
};

}  // namespace stablebc::dynamics
