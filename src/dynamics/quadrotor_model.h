#pragma once
/// \file
/// The quadrotor's equations of motion (spec section 2), written once for every
/// number type the project evaluates them in: double in the room's flights
/// (envs/quadrotor_room.h), float arrays in MPPI's batched rollouts
/// (experts/mppi.h, with its own vectorised tan), torch tensors in the
/// Stable-BC loss (dynamics/quadrotor.h). With x = (p, v), u = (thrust, roll, pitch):
///
///     p_dot = v,   v_dot = (a_g tan(pitch), -a_g tan(roll), thrust - a_g)
#include <tuple>

namespace stablebc::dynamics {

/// tan on |x| <= 0.4 from Lambert's continued fraction (7th convergent): its
/// error there is below 1e-12, far under single precision, and it vectorises
/// (MPPI's rollouts use it on float arrays; the quadrotor's angles are <= 0.4).
template <typename T>
auto tan_small(const T& x) {
  const auto x2 = x * x;
  return x * (135135.0f - x2 * (17325.0f - x2 * (378.0f - x2))) /
         (135135.0f - x2 * (62370.0f - x2 * (3150.0f - 28.0f * x2)));
}

/// v_dot as a tuple (x, y, z) for thrust, roll and pitch of any type T that
/// supports scalar arithmetic with G and `tan`.
template <class G, class T, class Tan>
auto quadrotor_acceleration(const T& thrust, const T& roll, const T& pitch, G gravity, Tan&& tan) {
  return std::make_tuple(gravity * tan(pitch), -gravity * tan(roll), thrust - gravity);
}

}  // namespace stablebc::dynamics
