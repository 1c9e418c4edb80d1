#pragma once
/// \file
/// A Boltzmann-rational choice of a planar action (spec section 1): sample
/// candidate actions uniformly in [-1, 1]^2, clip them to the speed bound,
/// score each with a cost, and pick one with probability proportional to
/// exp(-beta * cost). The intersection's human driver acts by it (part of the
/// environment), and so does the car's expert (experts/intersection_expert.h).
#include <cstdint>
#include <functional>
#include <random>

#include "stablebc/envs/vec2.h"

namespace stablebc::envs {

struct BoltzmannOptions {
  int64_t samples = 100;   ///< candidate actions per decision
  double beta = 20.0;      ///< rationality: larger picks the best candidate more often
  double max_speed = 1.0;  ///< candidates longer than this are rescaled to it
};

Vec2 boltzmann_action(const std::function<double(Vec2)>& cost, std::mt19937_64& rng,
                      const BoltzmannOptions& options = {});

}  // namespace stablebc::envs
