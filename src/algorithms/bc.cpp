// Behavior cloning: the mean squared error to the expert's actions.
#include "stablebc/algorithms/algorithm.h"

namespace stablebc::algorithms {

Algorithm bc() {
  Algorithm a;
  a.name = "bc";
  a.label = "BC";
  a.description = "behavior cloning: mean squared error to the expert's actions";
  return a;
}

}  // namespace stablebc::algorithms
