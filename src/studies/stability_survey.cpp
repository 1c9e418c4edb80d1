#include "stablebc/studies/stability_survey.h"

#include <fmt/format.h>
#include <torch/types.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <ostream>

#include "stablebc/algorithms/algorithm.h"
#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/dynamics/dynamics.h"
#include "stablebc/runner/data_plan.h"
#include "stablebc/runner/experiment_folder.h"
#include "stablebc/runner/reproduce.h"
#include "stablebc/runner/run_record.h"
#include "stablebc/reports/stability_table.h"
#include "stablebc/models/torchscript_export.h"
#include "stablebc/training/stability_report.h"

namespace stablebc::experiments {
namespace fs = std::filesystem;

SurveyResult survey_stability(const std::string& folder, std::ostream& log) {
  const ExperimentFolder results(folder);
  const auto stored = results.read();
  const std::string marker = results.marker();
  const GridSettings& o = stored.grid;
  const auto task = tasks::make_task(stored.task);
  // The states every algorithm of a repetition is judged on: the expert's
  // demonstrations as they are, the data of the task's first algorithm that
  // trains on them untransformed (BC), or else of its first algorithm.
  const auto& all = task->algorithms();
  const auto plain = std::find_if(all.begin(), all.end(), [](const std::string& name) {
    const auto& a = algorithms::find_algorithm(name);
    return !a.transform && !a.adjust && a.data == algorithms::DataSource::kDemonstrations &&
           a.loss == algorithms::Loss::kBC;
  });
  const std::string baseline = plain != all.end() ? *plain : all.front();
  const auto plan = make_data_plan(*task, task->algorithm(baseline), o.demos, o.seed, o.epochs, o.subject_draw);

  SurveyResult result;
  result.csv_path = results.file("stability.csv");
  // The file's rows not visited yet: an intermediate save keeps them, so an
  // interrupted survey loses no row of an earlier one (whose policy may be gone).
  std::map<std::string, StabilityRow> pending;
  if (fs::exists(result.csv_path))
    for (auto& r : read_stability_csv(result.csv_path)) pending[r.key.id()] = r;

  const auto records = results.records(stored);
  std::mutex log_mutex;
  DataStore store(folder, log, log_mutex);
  std::vector<StabilityRow> rows;
  auto save_so_far = [&] {
    auto all = rows;
    for (const auto& [id, row] : pending) all.push_back(row);
    write_stability_csv(result.csv_path, all);
  };
  size_t since_save = 0;
  for (size_t i = 0; i < records.size(); ++i) {
    const auto& rec = records[i];
    const auto it = pending.find(rec.key.id());
    const bool unchanged = it != pending.end() && it->second.final_loss == rec.final_loss;
    if (unchanged) rows.push_back(it->second), ++result.kept;
    if (it != pending.end()) pending.erase(it);  // kept, or stale: the run was trained again
    if (unchanged) continue;
    const std::string policy_path = results.run_dir(rec.key) + "/policy.pt";
    if (!fs::exists(policy_path)) {
      ++result.without_policy;
      continue;
    }
    models::ExportedPolicy policy(policy_path);
    const auto data = plan->data(rec.key, store).demos;
    policy.expect_dimensions(data.nx(), data.ny(), data.u.size(1));
    auto config = task->train_config(rec.key.algorithm);
    training::apply_config_json(config, o.training, marker);
    const auto dyn = dynamics::make_dynamics(policy.info().dynamics, data.nx());
    const loss::PolicyFn fn = [&policy](const torch::Tensor& s) { return policy.forward(s); };
    const auto report = training::stability_report(fn, *dyn, data, config.trainer.loss.eigen.dt);
    StabilityRow row;
    row.key = rec.key;
    row.final_loss = rec.final_loss;
    row.rows = report.rows;
    row.stable_fraction = report.stable_fraction;
    row.discrete_stable_fraction = report.discrete_stable_fraction;
    row.max_real_eig_median = report.max_real_eig.p50;
    row.max_real_eig_p90 = report.max_real_eig.p90;
    row.a2_norm_median = report.a2_norm.p50;
    rows.push_back(row);
    ++result.inspected;
    log << fmt::format("[inspect] {} {}/{} {}: {:.1f}% stable rows, median max Re eig(A1) {:.4f}\n", task->name(),
                       i + 1, records.size(), rec.key.id(), 100 * row.stable_fraction, row.max_real_eig_median);
    log.flush();
    if (++since_save == 20) save_so_far(), since_save = 0;  // an interrupted survey keeps what it did
  }
  write_stability_csv(result.csv_path, rows);  // rows of runs no longer recorded are dropped
  log << fmt::format("[inspect] {}: {} runs inspected, {} kept (unchanged since the last survey), {} without a policy here; wrote {}\n",
                     task->name(), result.inspected, result.kept, result.without_policy, result.csv_path);
  return result;
}

}  // namespace stablebc::experiments
