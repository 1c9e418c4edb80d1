// CCIL's augmented data trained with the Stable-BC loss.
#include "stablebc/algorithms/algorithm.h"

namespace stablebc::algorithms {

Algorithm ccil();

Algorithm ccil_stable_bc() {
  Algorithm a = ccil();  // its data transform
  a.name = "ccil_stable_bc";
  a.label = "CCIL + Stable-BC";
  a.description = "Stable-BC on CCIL's augmented data (known dynamics)";
  a.loss = Loss::kStableBC;
  a.compared_with = {"bc", "stable_bc", "ccil"};
  a.learned_dynamics_variant = "ccil_learned_stable_bc";
  return a;
}

}  // namespace stablebc::algorithms
