#include "stablebc/envs/boltzmann_choice.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "stablebc/common/random.h"

namespace stablebc::envs {

Vec2 boltzmann_action(const std::function<double(Vec2)>& cost, std::mt19937_64& rng, const BoltzmannOptions& o) {
  std::vector<Vec2> candidates(static_cast<size_t>(o.samples));
  std::vector<double> logits(candidates.size());
  double best = -INFINITY;
  for (size_t i = 0; i < candidates.size(); ++i) {
    const Vec2 raw{2.0 * uniform01(rng) - 1.0, 2.0 * uniform01(rng) - 1.0};
    candidates[i] = clip_norm(raw, o.max_speed);
    logits[i] = -o.beta * cost(candidates[i]);
    best = std::max(best, logits[i]);
  }
  // Softmax sampling, shifted by the largest logit so exp never overflows.
  double total = 0;
  for (auto& l : logits) total += (l = std::exp(l - best));
  double pick = uniform01(rng) * total;
  for (size_t i = 0; i < candidates.size(); ++i) {
    pick -= logits[i];
    if (pick < 0) return candidates[i];
  }
  return candidates.back();
}

}  // namespace stablebc::envs
