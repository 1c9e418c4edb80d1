#pragma once
/// \file
/// The weight initialisation of every network of the toolkit (the policy, the
/// autoencoder, CCIL's learned dynamics model): Xavier-uniform weights (Glorot
/// & Bengio 2010) and zero biases, drawn from an explicit, seeded generator.
#include <ATen/core/Generator.h>
#include <torch/nn/modules/linear.h>

#include <cstdint>

namespace stablebc::models {

/// A CPU generator seeded with `seed` (derive one per purpose: common/seed.h).
at::Generator make_generator(uint64_t seed);

/// Weights uniform in +-sqrt(6 / (fan_in + fan_out)), biases zero.
void xavier_uniform_init(torch::nn::Linear& layer, at::Generator& generator);

}  // namespace stablebc::models
