#include "stablebc/runner/run_grid.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <utility>

#include "stablebc/common/error.h"
#include "stablebc/runner/experiment_folder.h"

namespace stablebc::experiments {
namespace {

template <class T>
void keep_first_of_each(std::vector<T>& v) {
  std::vector<T> out;
  for (const auto& x : v)
    if (std::find(out.begin(), out.end(), x) == out.end()) out.push_back(x);
  v = std::move(out);
}

// The folder whose data this grid reuses must hold what it would collect: same task, same seed.
void check_shared_data(const tasks::Task& task, const ReproduceOptions& o) {
  if (o.shared_data.empty()) return;
  const ExperimentFolder shared(o.shared_data);
  if (!shared.has_marker())
    throw InputError(o.shared_data + " is not a stablebc results folder to share data from (no experiment.json)");
  const auto theirs = shared.read();
  if (theirs.task != task.name() || theirs.grid.seed != o.seed)
    throw InputError(fmt::format("{} holds data of task '{}' with seed {}; this grid is task '{}' with seed {}",
                                 o.shared_data, theirs.task, theirs.grid.seed, task.name(), o.seed));
}

}  // namespace

RunKey parse_run_id(const std::string& id) {
  const auto slash = id.find('/');
  long long d = 0, r = 0;
  char tail = 0;
  if (slash == std::string::npos || std::sscanf(id.c_str() + slash + 1, "demos%lld_rep%lld%c", &d, &r, &tail) != 2)
    throw UsageError("--only expects ALGORITHM/demosD_repR (e.g. stable_bc/demos5_rep3), got '" + id + "'");
  return {id.substr(0, slash), d, r};
}

RunGrid::RunGrid(const tasks::Task& task, ReproduceOptions o) : task_(task), options_(std::move(o)) {
  auto& g = options_;
  if (g.algorithms.empty()) g.algorithms = task.default_algorithms();
  // A run asked for twice is one run (two jobs must never train one folder).
  std::sort(g.demos.begin(), g.demos.end());
  g.demos.erase(std::unique(g.demos.begin(), g.demos.end()), g.demos.end());
  keep_first_of_each(g.algorithms);
  if (g.rollouts <= 0) g.rollouts = task.default_rollouts();
  g.training = canonical_training(g.training, "training settings");  // the marker compares it
  for (const auto& a : g.algorithms) {
    plans_[a] = make_data_plan(task, task.algorithm(a), g.demos, g.seed, g.epochs, g.subject_draw);
    auto check = task.train_config(a);  // a bad value stops the reproduction before its first run
    training::apply_config_json(check, g.training, "training settings");
  }
  if (g.demos.empty() || g.reps <= 0) throw UsageError("reproduce: need at least one demo count and rep");
  constexpr int64_t kMaxRuns = 1000000;  // far beyond any grid; keeps the plan in memory
  if (g.reps > kMaxRuns || static_cast<int64_t>(g.demos.size() * g.algorithms.size()) * g.reps > kMaxRuns)
    throw UsageError(fmt::format("reproduce: --reps {} with {} demo counts and {} algorithms is more than {} runs",
                                 g.reps, g.demos.size(), g.algorithms.size(), kMaxRuns));
  check_shared_data(task, g);
  for (const auto& id : g.only) {  // single runs of this grid, each named as in the records' paths
    const auto key = parse_run_id(id);
    const bool in_grid = std::find(g.algorithms.begin(), g.algorithms.end(), key.algorithm) != g.algorithms.end() &&
                         std::find(g.demos.begin(), g.demos.end(), key.amount) != g.demos.end() && key.rep >= 0 &&
                         key.rep < g.reps;
    if (!in_grid) throw UsageError("--only " + id + " is not a run of this grid");
    only_.push_back(key);
  }
  if (g.data_only && only_.empty()) throw UsageError("--data-only needs --only: the runs whose data to make");
}

std::vector<RunKey> RunGrid::runs() const {
  auto wanted = [&](const RunKey& k) {
    return only_.empty() || std::any_of(only_.begin(), only_.end(), [&](const RunKey& x) {
             return x.algorithm == k.algorithm && x.amount == k.amount && x.rep == k.rep;
           });
  };
  std::vector<RunKey> out;
  for (int64_t demos : options_.demos)
    for (int64_t rep = 0; rep < options_.reps; ++rep)
      for (const auto& alg : options_.algorithms) {
        RunKey key{alg, demos, rep};
        if (wanted(key)) out.push_back(key);
      }
  return out;
}

std::string RunGrid::shared_item(const RunKey& key) const {
  return task_.info().trains_encoder ? ExperimentFolder::prepared_name(key) : plan(key.algorithm).data_id(key);
}

bool RunGrid::shared_item_made(const RunKey& key) const {
  // Here, or in the shared_data folder the run would adopt it from (DataStore::adopt).
  auto made_in = [&](const std::string& folder) {
    if (!plan(key.algorithm).made(key, folder)) return false;
    return !task_.info().trains_encoder || task_.prepared(ExperimentFolder(folder).prepared_dir(key));
  };
  if (made_in(options_.out_dir)) return true;
  return !options_.shared_data.empty() && plan(key.algorithm).adopts() && made_in(options_.shared_data);
}

}  // namespace stablebc::experiments
