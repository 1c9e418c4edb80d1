// Stable-BC with the discrete-time criterion: the eigenvalues of the one-step
// map I + dt A inside the unit circle (less the margin) instead of Re eig(A) < 0.
// The two differ where A has large eigenvalues: below -2/dt on the real axis
// the continuous test passes and the stepped closed loop still diverges.
#include "stablebc/algorithms/algorithm.h"

namespace stablebc::algorithms {

Algorithm stable_bc();

Algorithm stable_bc_discrete() {
  Algorithm a = stable_bc();
  a.name = "stable_bc_discrete";
  a.label = "Stable-BC (discrete criterion)";
  a.description = "Stable-BC penalising |eig(I + dt A)| beyond 1 - margin (dt: the task's control step)";
  a.adjust = [](training::TrainRunConfig& c) { c.trainer.loss.eigen.stability = loss::Stability::kDiscrete; };
  a.compared_with = {"bc", "stable_bc"};
  a.relative_cost = 1.3;  // no trace shortcut for fully unstable samples (docs/weights.md)
  return a;
}

}  // namespace stablebc::algorithms
