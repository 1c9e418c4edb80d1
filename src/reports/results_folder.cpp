#include "stablebc/reports/results_folder.h"

#include <algorithm>
#include <filesystem>
#include <utility>

#include "stablebc/common/error.h"
#include "stablebc/runner/experiment_folder.h"
#include "stablebc/runner/profile.h"

namespace stablebc::experiments {
namespace fs = std::filesystem;

std::vector<std::string> task_folders(const std::string& dir) {
  if (!fs::is_directory(dir)) throw InputError(dir + ": no such folder (expected a results folder)");
  if (ExperimentFolder(dir).has_marker()) return {dir};
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory() && ExperimentFolder(e.path().string()).has_marker())
      names.push_back(e.path().filename().string());
  const auto order = profile_tasks();
  auto rank = [&](const std::string& n) {
    return std::make_pair(std::find(order.begin(), order.end(), n) - order.begin(), n);
  };
  std::sort(names.begin(), names.end(), [&](const auto& a, const auto& b) { return rank(a) < rank(b); });
  if (names.empty())
    throw InputError(dir + ": no results here (expected " + dir +
                     "/<task>/experiment.json; make them with `stablebc reproduce --all` or `reproduce --task`)");
  for (auto& n : names) n = dir + "/" + n;
  return names;
}

}  // namespace stablebc::experiments
