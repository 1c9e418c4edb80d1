// CCIL (Ke et al. 2023) in the reference's form for the known dynamics
// x(t+1) = x(t) + step * u: BC on the demonstrations and their perturbed copies.
#include "stablebc/algorithms/algorithm.h"
#include "stablebc/augment/ccil.h"

namespace stablebc::algorithms {

Algorithm ccil() {
  Algorithm a;
  a.name = "ccil";
  a.label = "CCIL";
  a.description = "BC on the demonstrations augmented with corrective labels (known dynamics)";
  a.transform = [](const datasets::Dataset& demos, uint64_t seed, const DataContext& context) {
    augment::CcilOptions options;
    options.noise_std = context.state_noise;
    options.step = context.step;
    return augment::ccil_augment(demos, options, seed);
  };
  a.compared_with = {"bc", "stable_bc"};
  a.learned_dynamics_variant = "ccil_learned";
  a.row_factor = static_cast<double>(1 + augment::CcilOptions{}.copies);  // the pairs and their copies
  return a;
}

}  // namespace stablebc::algorithms
