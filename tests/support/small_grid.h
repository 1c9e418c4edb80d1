#pragma once
// The runner's smallest useful grid, for tests that reproduce end to end.
#include <string>

#include "stablebc/runner/reproduce.h"

namespace stablebc::testing {

// 2 demonstrations, 2 repetitions, BC and Stable-BC, 3 epochs, 3 rollouts per
// test, 2 parallel jobs, into `out`. Tests change the fields they are about.
experiments::ReproduceOptions small_grid(const std::string& out);

// Leaves a damaged checkpoint in a run's folder (made if missing), which makes
// that run fail when it resumes its training from it.
void damage_checkpoint(const std::string& run_dir);

}  // namespace stablebc::testing
