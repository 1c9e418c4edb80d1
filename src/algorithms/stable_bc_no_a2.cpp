// Model-free Stable-BC with the eigenvalue term alone (lambda1 = 0): which term
// of the loss does what.
#include "stablebc/algorithms/algorithm.h"

namespace stablebc::algorithms {

Algorithm stable_bc();

Algorithm stable_bc_no_a2() {
  Algorithm a = stable_bc();
  a.name = "stable_bc_no_a2";
  a.label = "Stable-BC (eigenvalue term only)";
  a.description = "Stable-BC without the ||A2|| term (lambda1 = 0)";
  a.adjust = [](training::TrainRunConfig& c) { c.trainer.loss.lambda_a2 = 0.0; };
  a.compared_with = {"bc", "stable_bc"};
  return a;
}

}  // namespace stablebc::algorithms
