// BC on the demonstrations and copies of them with noise on the robot's state
// and the labels left as they are: the naive augmentation that CCIL improves
// on (CCIL relabels each perturbed state with the action that still reaches
// the demonstrated next state). A control for "does any augmentation help?".
#include <torch/types.h>

#include "stablebc/algorithms/algorithm.h"
#include "stablebc/augment/ccil.h"
#include "stablebc/common/normal.h"
#include "stablebc/common/random.h"

namespace stablebc::algorithms {
namespace {

// The same copies and noise as CCIL's augmentation, so that only the labels differ.
datasets::Dataset with_state_noise(const datasets::Dataset& demos, uint64_t seed, const DataContext& context) {
  const int64_t copies = augment::CcilOptions{}.copies;
  const double noise_std = context.state_noise;
  auto rng = make_rng(seed);
  datasets::Dataset out = demos;
  const int64_t n = demos.size(), nx = demos.nx();
  for (int64_t c = 0; c < copies; ++c) {
    auto noise = torch::empty({n, nx}, torch::kFloat64);
    double* p = noise.data_ptr<double>();
    for (int64_t i = 0; i < n * nx; ++i) p[i] = noise_std * standard_normal(rng);
    datasets::Dataset copy = demos;
    copy.x = demos.x + noise;  // the label stays the demonstrated action
    out = datasets::concat(out, copy);
  }
  return out;
}

}  // namespace

Algorithm bc_state_noise() {
  Algorithm a;
  a.name = "bc_state_noise";
  a.label = "BC + state noise";
  a.description = "BC on the demonstrations and noisy copies of their states, labels unchanged";
  a.transform = with_state_noise;
  a.compared_with = {"bc", "ccil"};
  a.row_factor = static_cast<double>(1 + augment::CcilOptions{}.copies);  // the demonstrations and their noisy copies
  return a;
}

}  // namespace stablebc::algorithms
