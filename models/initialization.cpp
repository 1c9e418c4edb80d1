#include "stablebc/models/initialization.h"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <cmath>

namespace stablebc::models {

at::Generator make_generator(uint64_t seed) { return at::make_generator<at::CPUGeneratorImpl>(seed); }

void xavier_uniform_init(torch::nn::Linear& layer, at::Generator& generator) {
  torch::NoGradGuard no_grad;
  const auto fan_out = static_cast<double>(layer->weight.size(0));
  const auto fan_in = static_cast<double>(layer->weight.size(1));
  const double bound = std::sqrt(6.0 / (fan_in + fan_out));
  layer->weight.uniform_(-bound, bound, generator);
  layer->bias.zero_();
}

}  // namespace stablebc::models
