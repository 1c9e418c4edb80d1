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

/// v_dot as a tuple (x, y, z) for thrust, roll and pitch of any type T that
/// supports scalar arithmetic with G and `tan`.
template <class G, class T, class Tan>
auto quadrotor_acceleration(const T& thrust, const T& roll, const T& pitch, G gravity, Tan&& tan) {
  return std::make_tuple(gravity * tan(pitch), -gravity * tan(roll), thrust - gravity);
}

}  // namespace stablebc::dynamics
