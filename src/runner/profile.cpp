#include "stablebc/runner/profile.h"

#include <algorithm>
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
      {"arm",
       "beyond the paper: the 7-DoF arm in both control modes, 10 repetitions (about 12 CPU-hours)",
       {{"arm", {5, 10, 20, 50, 100}, {"bc", "stable_bc", "ccil", "ccil_stable_bc", "dart"}, 10},
        {"arm_acceleration", {5, 10, 20, 50, 100}, {"bc", "stable_bc"}, 10}}},
  };
  return all;
}

const Profile& find_profile(const std::string& name) {
  for (const auto& p : profiles())
    if (p.name == name) return p;
  std::string names;
  for (const auto& p : profiles()) names += (names.empty() ? "" : ", ") + p.name;
  throw UsageError("unknown profile '" + name + "' (expected one of: " + names + ")");
}

const TaskGrid* full_grid(const std::string& task) {
  for (const auto& g : find_profile("paper").grids)
    if (g.task == task) return &g;
  for (const auto& p : profiles())
    for (const auto& g : p.grids)
      if (g.task == task) return &g;
  return nullptr;
}

std::vector<std::string> profile_tasks() {
  std::vector<std::string> tasks;
  for (const auto& g : find_profile("paper").grids) tasks.push_back(g.task);
  for (const auto& p : profiles())
    for (const auto& g : p.grids)
      if (std::find(tasks.begin(), tasks.end(), g.task) == tasks.end()) tasks.push_back(g.task);
  return tasks;
}

}  // namespace stablebc::experiments
