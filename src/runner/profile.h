#pragma once
/// \file
/// The paper as a whole: a profile is every task's grid (data amounts,
/// algorithms, repetitions), run one task after the other into
/// OUT/TASK/, each a resumable reproduction (runner/reproduce.h); the
/// whole profile is run by studies/reproduce_all.h.
/// `paper` is the paper's full grid; `quick` a subset of its runs, with the
/// same seeds and settings, so that a run is never made twice whichever
/// profile made it first.
#include <cstdint>
#include <string>
#include <vector>

namespace stablebc::experiments {

struct TaskGrid {
  std::string task;
  std::vector<int64_t> demos;
  std::vector<std::string> algorithms;
  int64_t reps = 10;
};

struct Profile {
  std::string name;
  std::string description;
  std::vector<TaskGrid> grids;
};

/// "quick", "paper" and "arm" (the project's own arm task, beyond the paper).
const std::vector<Profile>& profiles();
/// UsageError listing the names for an unknown one.
const Profile& find_profile(const std::string& name);
/// The task's full grid: the paper's for the paper's tasks, else that of the
/// first profile that runs it; null for a task no profile runs.
const TaskGrid* full_grid(const std::string& task);
/// Every task some profile runs, the paper's first, in the profiles' order.
std::vector<std::string> profile_tasks();

}  // namespace stablebc::experiments
