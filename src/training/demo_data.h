#pragma once
/// \file
/// A small built-in problem for the README's demo and for tests: a 2-D point
/// (x) drives to a goal (y) at unit speed, x(t+1) = x(t) + u, with a slightly
/// noisy expert u = clip(goal - x, 1) + N(0, noise^2).
#include <cstdint>

#include "stablebc/datasets/dataset.h"

namespace stablebc::training {

struct DemoDataOptions {
  int64_t episodes = 10;   ///< demonstrations
  int64_t steps = 20;      ///< steps per demonstration
  double noise = 0.05;     ///< expert action noise std
  uint64_t seed = 0;
};

datasets::Dataset make_demo_data(const DemoDataOptions& options);

}  // namespace stablebc::training
