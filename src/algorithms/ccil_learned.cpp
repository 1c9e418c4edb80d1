// CCIL as its paper describes it for unknown dynamics: corrective labels from
// a learned, Lipschitz-regularised dynamics model.
#include "stablebc/algorithms/algorithm.h"
#include "stablebc/augment/ccil_learned.h"

namespace stablebc::algorithms {

Algorithm ccil_learned() {
  Algorithm a;
  a.name = "ccil_learned";
  a.label = "CCIL (learned dynamics)";
  a.description = "BC on CCIL's corrective labels from a learned dynamics model";
  a.transform = [](const datasets::Dataset& demos, uint64_t seed, const DataContext&) {
    return augment::ccil_learned_augment(demos, augment::LearnedCcilOptions{}, seed);
  };
  a.compared_with = {"bc", "stable_bc", "ccil"};
  a.row_factor = 2.0;  // at most one label per pair (those within the bound); its dynamics model is not costed
  return a;
}

}  // namespace stablebc::algorithms
