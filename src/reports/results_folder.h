#pragma once
/// \file
/// A results folder holds one folder per task (`reproduce --all`), or is one
/// task's folder itself (`reproduce --task`); `report` and `inspect --results`
/// take either.
#include <string>
#include <vector>

namespace stablebc::experiments {

/// The task folders of a results folder: DIR itself if it is one task's
/// folder (DIR/experiment.json), else its sub-folders that are, in the
/// paper's order of tasks and then by name. InputError naming DIR when it is
/// not a folder or holds no task folder.
std::vector<std::string> task_folders(const std::string& dir);

}  // namespace stablebc::experiments
