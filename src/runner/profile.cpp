#include "stablebc/runner/profile.h"

#include <string>
#include <vector>

#include "stablebc/common/error.h"

namespace stablebc::experiments {

const std::vector<Profile>& profiles() {
  static const std::vector<Profile> all = {
      {"quick",
       "a subset of the paper's runs: the smallest counts, 3 repetitions (about 30 min on 2 cores)",
       {{"intersection", {5, 20}, {"bc", "stable_bc", "ccil", "ccil_stable_bc"}, 3},
        {"quadrotor", {5, 10}, {"bc", "dart", "stable_bc"}, 3},
        {"visual", {100, 500}, {"bc", "stable_bc"}, 3},
        {"air_hockey", {15, 60}, {"bc", "stable_bc"}, 3}}},
      {"paper",
       "the paper's full grid, 10 repetitions (many hours on 2 cores)",
       {{"intersection", {2, 5, 10, 20, 50, 100, 200, 500}, {"bc", "stable_bc", "ccil", "ccil_stable_bc"}, 10},
        {"quadrotor", {5, 10, 20, 40, 60, 100}, {"bc", "dart", "stable_bc"}, 10},
        {"visual", {100, 250, 500, 1000}, {"bc", "stable_bc"}, 10},
        {"air_hockey", {15, 60, 120, 1200}, {"bc", "stable_bc"}, 10}}},
  };
  return all;
}

const Profile& find_profile(const std::string& name) {
  for (const auto& p : profiles())
    if (p.name == name) return p;
  throw UsageError("unknown profile '" + name + "' (expected quick or paper)");
}

}  // namespace stablebc::experiments
