// CCIL with a learned dynamics model, trained with the Stable-BC loss.
#include "stablebc/algorithms/algorithm.h"

namespace stablebc::algorithms {

Algorithm ccil_learned();

Algorithm ccil_learned_stable_bc() {
  Algorithm a = ccil_learned();  // its data transform
  a.name = "ccil_learned_stable_bc";
  a.label = "CCIL (learned) + Stable-BC";
  a.description = "Stable-BC on CCIL's corrective labels from a learned dynamics model";
  a.loss = Loss::kStableBC;
  a.compared_with = {"bc", "stable_bc", "ccil_learned", "ccil_stable_bc"};
  a.row_factor = 2.0;  // at most one label per pair (those within the bound); its dynamics model is not costed
  return a;
}

}  // namespace stablebc::algorithms
