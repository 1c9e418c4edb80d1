#pragma once
/// \file
/// CCIL as its paper describes it for unknown dynamics (Ke et al. 2023): learn a
/// Lipschitz-regularised model of the state change, s(t+1) - s(t) = f_hat(s, a)
/// with s = (x, y), then generate corrective labels by backward Euler: the state
/// s_G that the demonstrated action a_t carries into s_t, s_G = s_t - f_hat(s_G, a_t)
/// (solved by fixed-point iteration from s_t), labelled a_t, kept only when
/// ||s_G - s_t|| stays under a bound (where the model is trusted).
#include <cstdint>
#include <iosfwd>

#include "stablebc/datasets/dataset.h"

namespace stablebc::augment {

struct LearnedCcilOptions {
  std::vector<int64_t> hidden = {64, 64};  ///< dynamics model widths (tanh)
  int64_t epochs = 1000;                   ///< full-batch Adam steps on the transitions
  double lr = 1e-3;                        ///< Adam learning rate
  double lipschitz_weight = 1e-2;          ///< weight of the mean squared Frobenius norm of d f_hat / d(s, a)
  int64_t fixed_point_iterations = 5;      ///< backward-Euler iterations
  double label_bound = 1.5;                ///< keep labels with ||s_G - s_t|| below this (m; speeds are <= 1 per car)
};

struct LearnedCcilReport {
  double model_mse = 0;       ///< final training error of f_hat on the transitions
  int64_t generated = 0;      ///< backward-Euler states computed
  int64_t kept = 0;           ///< of those, within the bound
};

/// The demonstrations followed by the kept corrective samples. Needs episodes
/// with consecutive time steps (transitions are taken within an episode).
datasets::Dataset ccil_learned_augment(const datasets::Dataset& demos, const LearnedCcilOptions& options,
                                       uint64_t seed, LearnedCcilReport* report = nullptr);

}  // namespace stablebc::augment
