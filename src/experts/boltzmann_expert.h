#pragma once
/// \file
/// The simulated expert of the intersection task (spec section 1): sample
/// candidate actions uniformly in [-1, 1]^2, clip them to the speed bound,
/// score each with a cost, and pick one with probability proportional to
/// exp(-beta * cost) (a Boltzmann-rational human).
#include <cstdint>
#include <functional>
#include <random>

#include "stablebc/envs/vec2.h"

namespace stablebc::experts {

struct BoltzmannOptions {
  int64_t samples = 100;   ///< candidate actions per decision
  double beta = 20.0;      ///< rationality: larger picks the best candidate more often
  double max_speed = 1.0;  ///< candidates longer than this are rescaled to it
};

envs::Vec2 boltzmann_action(const std::function<double(envs::Vec2)>& cost, std::mt19937_64& rng,
                            const BoltzmannOptions& options = {});

}  // namespace stablebc::experts
