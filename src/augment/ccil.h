#pragma once
/// \file
/// CCIL data augmentation (Ke et al. 2023), in the reference's minimal form for
/// known dynamics x(t+1) = x(t) + step * u: for every pair, copies whose robot
/// state is perturbed, x' = x + N(0, noise_std^2), labelled with the action
/// that still reaches the demonstrated next state, u' = u + (x - x') / step.
#include <cstdint>

#include "stablebc/datasets/dataset.h"

namespace stablebc::augment {

struct CcilOptions {
  int64_t copies = 3;      ///< perturbed copies per demonstrated pair
  double noise_std = 0.2;  ///< std of the robot-state perturbation, m
  double step = 1.0;       ///< the control step of the known dynamics
};

/// The demonstrations followed by their perturbed copies (episode ids and time
/// steps are kept, so a split by episode keeps each copy with its original).
datasets::Dataset ccil_augment(const datasets::Dataset& demos, const CcilOptions& options,
                               uint64_t seed);

}  // namespace stablebc::augment
