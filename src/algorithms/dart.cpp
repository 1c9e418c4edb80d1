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
  a.relative_cost = 5.0;  // its rounds: the expert queried and a learner trained per round
  return a;
}

}  // namespace stablebc::algorithms
