// Stable-BC: BC plus the eigenvalue term on the closed-loop Jacobian A (and,
// in the model-free form, ||A2||); the task chooses the form and weights.
#include "stablebc/algorithms/algorithm.h"

namespace stablebc::algorithms {

Algorithm stable_bc() {
  Algorithm a;
  a.name = "stable_bc";
  a.label = "Stable-BC";
  a.description = "BC plus the penalty on unstable eigenvalues of the closed-loop Jacobian";
  a.loss = Loss::kStableBC;
  a.compared_with = {"bc", "dart"};
  return a;
}

}  // namespace stablebc::algorithms
