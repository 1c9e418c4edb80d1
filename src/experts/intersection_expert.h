#pragma once
/// \file
/// The car's expert at the intersection (spec section 1): a Boltzmann-rational
/// choice (envs/boltzmann_choice.h) under the car's cost, which weighs the
/// distance to its goal and the closeness of the human's car.
#include <random>

#include "stablebc/envs/intersection.h"

namespace stablebc::experts {

/// The expert's action for the car at the environment's current state.
envs::Vec2 intersection_car_action(const envs::Intersection& env, std::mt19937_64& rng);

}  // namespace stablebc::experts
