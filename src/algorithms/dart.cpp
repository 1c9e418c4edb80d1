// DART (Laskey et al. 2017): BC on expert data collected with noise injected
// into the executed action, the noise re-estimated from the learner after
// every round. The rounds come from the task (tasks::RoundCollection).
#include "stablebc/algorithms/algorithm.h"

namespace stablebc::algorithms {

Algorithm dart() {
  Algorithm a;
  a.name = "dart";
  a.label = "DART";
  a.description = "BC on expert rounds collected with the learner's estimated noise injected";
  a.data = DataSource::kOwnRounds;
  a.compared_with = {"bc"};
  // Its rounds are data (tasks::RoundCollection), which the pool's ETA counts
  // apart (runner/run_eta.h) and the --all plan leaves out, as every task's
  // data: the run itself trains once, as BC's does on as many rows (measured:
  // 1.0x BC at 100 demonstrations, on the arm and the quadrotor alike).
  return a;
}

}  // namespace stablebc::algorithms
