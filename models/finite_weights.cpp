#include "stablebc/models/finite_weights.h"

#include <torch/nn/module.h>
#include <torch/types.h>

#include "stablebc/common/error.h"

namespace stablebc::models {

std::string first_non_finite(const NamedTensors& named) {
  for (const auto& [name, t] : named)
    if (t.defined() && t.is_floating_point() && !torch::isfinite(t).all().item<bool>()) return name;
  return "";
}

void expect_finite_weights(const NamedTensors& named, const std::string& where,
                           const std::string& why) {
  const std::string bad = first_non_finite(named);
  if (!bad.empty())
    throw InputError(where + ": weight '" + bad + "' holds NaN or infinite values" +
                     (why.empty() ? "" : " " + why));
}

NamedTensors named_weights(const torch::nn::Module& module) {
  NamedTensors out;
  for (const auto& p : module.named_parameters()) out.emplace_back(p.key(), p.value());
  for (const auto& b : module.named_buffers()) out.emplace_back(b.key(), b.value());
  return out;
}

}  // namespace stablebc::models
