#include "stablebc/runner/experiment_folder.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <utility>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/runner/grid_run.h"

namespace stablebc::experiments {
namespace fs = std::filesystem;

ExperimentFolder::ExperimentFolder(std::string root) : root_(std::move(root)) {}

std::string ExperimentFolder::marker() const { return root_ + "/experiment.json"; }
std::string ExperimentFolder::data_dir() const { return root_ + "/data"; }
std::string ExperimentFolder::data_file(const std::string& name) const { return data_dir() + "/" + name; }
std::string ExperimentFolder::prepared_dir(const RunKey& key) const { return data_file(prepared_name(key)); }
std::string ExperimentFolder::run_dir(const RunKey& key) const { return root_ + "/runs/" + key.id(); }
std::string ExperimentFolder::record_path(const RunKey& key) const { return run_dir(key) + ".json"; }
std::string ExperimentFolder::file(const std::string& name) const { return root_ + "/" + name; }
std::string ExperimentFolder::figure(const std::string& name) const { return root_ + "/figures/" + name + ".png"; }

std::string ExperimentFolder::prepared_name(const RunKey& key) { return key.name() + "_prepared"; }

bool ExperimentFolder::has_marker() const { return fs::exists(marker()); }

ExperimentFolder::Marker ExperimentFolder::read() const {
  const std::string path = marker();
  if (!fs::exists(path)) throw InputError(path + ": cannot open (is " + root_ + " a stablebc results folder?)");
  Marker m;
  std::string text;
  try {
    text = read_text_file(path);
    m.task = apply_reproduce_settings(m.grid, text, path);
  } catch (const UsageError& e) {  // a training key that names the run
    throw InputError(path + ": " + e.what());
  }
  if (m.task.empty()) throw InputError(path + ": names no task; is " + root_ + " a results folder?");
  const auto known = tasks::task_list();
  if (std::find(known.begin(), known.end(), m.task) == known.end())
    throw InputError(fmt::format("{}: unknown task '{}'", path, m.task));
  return m;
}

void ExperimentFolder::refuse_foreign() const {
  if (!fs::exists(root_) || has_marker()) return;
  if (!fs::is_directory(root_)) throw InputError(root_ + " is a file; --out takes a folder");
  for (const auto& entry : fs::directory_iterator(root_))
    if (entry.path().filename() != FolderLock::kFileName)
      throw InputError(root_ + " exists and is not a stablebc results folder; choose another --out");
}

void ExperimentFolder::check_claim(const std::string& task, const GridSettings& grid) const {
  if (!has_marker()) return refuse_foreign();
  const auto stored = read();
  if (stored.task != task)
    throw InputError(fmt::format("{} holds results of task '{}', not '{}'; choose another --out", root_, stored.task,
                                 task));
  for (const auto& d : run_defining_differences(stored.grid, grid))
    throw InputError(fmt::format("{} holds results made with {} {}, this run asks for {}; choose another --out", root_,
                                 d.flag, d.was, d.now));
}

void ExperimentFolder::claim(const std::string& task, const GridSettings& grid) const {
  check_claim(task, grid);  // with the marker missing: again, now that the caller holds the lock
  const std::string mine = reproduce_settings_json(task, grid);
  if (has_marker() && read_text_file(marker()) == mine) return;
  write_text_atomically(marker(), mine);
}

std::unique_ptr<FolderLock> ExperimentFolder::lock(const std::string& what, FolderLock::Mode mode) const {
  return std::make_unique<FolderLock>(root_, what, mode);
}

RunRecord ExperimentFolder::record(const std::string& task, const RunKey& key, const GridSettings& grid) const {
  auto r = load_record(record_path(key), task, key);
  check_record_of_grid(r, record_path(key), task, grid);
  return r;
}

std::vector<RunRecord> ExperimentFolder::records(const Marker& marker) const {
  auto records = load_records(root_, marker.task);
  for (const auto& r : records) check_record_of_grid(r, record_path(r.key), marker.task, marker.grid);
  return records;
}

}  // namespace stablebc::experiments
