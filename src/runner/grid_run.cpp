#include "stablebc/runner/grid_run.h"

#include "stablebc/models/runtime_export.h"

#include <fmt/format.h>
#include <torch/types.h>

#include <algorithm>
#include <chrono>
#include <sstream>
#include <nlohmann/json.hpp>

#include "stablebc/common/duration.h"
#include "stablebc/common/error.h"
#include "stablebc/common/seed.h"
#include "stablebc/common/shell_quote.h"
#include "stablebc/runner/blas_kernels.h"
#include "stablebc/runner/code_version.h"
#include "stablebc/runner/experiment_folder.h"
#include "stablebc/models/torchscript_export.h"

namespace stablebc::experiments {
namespace {

using Clock = std::chrono::steady_clock;

template <typename T>
std::string comma_list(const std::vector<T>& v) {
  std::string out;
  for (const auto& x : v) out += fmt::format("{}{}", out.empty() ? "" : ",", x);
  return out;
}

// A command's flags with their values ("--epochs 30"), but for the grid's
// extent, which a folder's grid may grow without changing its runs.
std::vector<std::string> run_defining_flags(const std::string& command) {
  std::istringstream in(command);
  std::vector<std::string> tokens;
  for (std::string t; in >> t;) tokens.push_back(t);
  std::vector<std::string> flags;
  for (size_t i = 0; i < tokens.size(); ++i) {
    if (tokens[i].rfind("--", 0) != 0) continue;
    std::string flag = tokens[i];
    if (i + 1 < tokens.size() && tokens[i + 1].rfind("--", 0) != 0) flag += " " + tokens[++i];
    if (flag.rfind("--demos ", 0) != 0 && flag.rfind("--reps ", 0) != 0 && flag.rfind("--algs ", 0) != 0)
      flags.push_back(flag);
  }
  return flags;
}

// The flags of `a` that `b` lacks, as one string ("--epochs 100 --rollouts 3").
std::string missing_from(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  std::string out;
  for (const auto& f : a)
    if (std::find(b.begin(), b.end(), f) == b.end()) out += (out.empty() ? "" : " ") + f;
  return out.empty() ? "nothing else" : out;
}

}  // namespace

uint64_t data_seed(uint64_t base, int64_t demos, int64_t rep) {
  return derive_seed(base, SeedPurpose::kRunData, {static_cast<uint64_t>(demos), static_cast<uint64_t>(rep)});
}
uint64_t train_seed(uint64_t base, int64_t rep) {
  return derive_seed(base, SeedPurpose::kRunTraining, {static_cast<uint64_t>(rep)});
}
uint64_t eval_seed(uint64_t base, int64_t rep) {
  return derive_seed(base, SeedPurpose::kRunEvaluation, {static_cast<uint64_t>(rep)});
}

PreparedRun prepare_run(const RunGrid& grid, const RunKey& key, DataStore& store) {
  const auto& task = grid.task();
  const auto& o = grid.options();
  const ExperimentFolder folder(o.out_dir);
  // The job's own work, not its wait for another's data. The thread's clock
  // is the whole cost because every job runs on one thread: each worker sets
  // torch (and with it OpenMP, which the MPPI expert uses) to one thread.
  TORCH_CHECK(torch::get_num_threads() == 1, "prepare_run: a job runs on one thread, this one on ",
              torch::get_num_threads());
  const double cpu_start = thread_cpu_seconds();
  PreparedRun p;
  p.data = grid.plan(key.algorithm).data(key, store);
  auto& config = p.config;
  config = task.train_config(key.algorithm);
  training::apply_config_json(config, o.training, "the reproduction's training settings");
  config.seed = train_seed(o.seed, key.rep);
  if (o.epochs > 0) config.trainer.epochs = o.epochs;
  config.trainer.log_every = 0;
  config.trainer.checkpoint_every = std::max<int64_t>(1, config.trainer.epochs / 8);
  config.out_dir = folder.run_dir(key);
  config.resume = true;  // an interrupted training continues from its checkpoint
  {  // task work shared by the repetition's algorithms (the visual autoencoder)
    const std::string work = folder.prepared_dir(key);
    const auto held = store.hold(work);
    store.adopt(work);
    task.prepare(config, p.data.demos, work, nullptr);
  }
  p.seconds = thread_cpu_seconds() - cpu_start;
  return p;
}

std::string record_config(const std::string& config_json, const std::string& out_dir) {
  auto config = nlohmann::json::parse(config_json);
  const std::string prefix = out_dir + "/";
  for (auto& [key, value] : config.items())
    if (value.is_string() && value.get<std::string>().rfind(prefix, 0) == 0)
      value = value.get<std::string>().substr(prefix.size());
  return config.dump();
}

RunRecord execute_run(const RunGrid& grid, const RunKey& key, PreparedRun prepared) {
  const auto& task = grid.task();
  const auto& o = grid.options();
  RunRecord r;
  r.task = task.name();
  r.key = key;
  r.train_seed = train_seed(o.seed, key.rep);
  r.eval_seed = eval_seed(o.seed, key.rep);
  r.command = run_command(task.name(), o, key);
  r.code = code_version();
  r.blas = blas_kernels();
  r.data_seed = prepared.data.seed;
  r.collect_seconds = prepared.seconds;  // with the visual autoencoder's training, which no other field counts
  const auto& demos = prepared.data.demos;
  const auto& config = prepared.config;
  const auto train_start = Clock::now();
  const auto data = task.training_data(key.algorithm, demos, r.train_seed);
  const auto trained = training::run_training(config, data, nullptr);
  // A training resumed from its checkpoint has run partly in an earlier
  // process: its epochs' clock (cumulative over resumes) counts that part too.
  r.train_seconds = std::max(seconds_since(train_start), trained.history.back().seconds);
  r.train_rows = data.size();
  r.final_loss = trained.history.back().total;
  r.config_json = record_config(trained.config_json, o.out_dir);

  const auto eval_start = Clock::now();
  models::ExportedPolicy policy(trained.policy_path);
  if (task.info().eval_backend == "runtime") policy.set_backend(models::runtime_backend(policy));
  for (int test : task.test_cases()) {
    tasks::EvalOptions eo;
    eo.test_case = test;
    eo.rollouts = o.rollouts;
    eo.seed = r.eval_seed;
    const auto res = task.evaluate(policy, eo);
    r.tests[test] = {res.mean, res.sem, static_cast<int64_t>(res.scores.size()), res.scores, res.details};
  }
  r.eval_seconds = seconds_since(eval_start);
  return r;
}

std::string run_command(const std::string& task, const GridSettings& o, const RunKey& key) {
  std::string c = fmt::format("stablebc reproduce --task {} --demos {} --reps {} --algs {} --seed {} --epochs {} "
                              "--rollouts {}",
                              task, comma_list(o.demos), o.reps, comma_list(o.algorithms), o.seed, o.epochs,
                              o.rollouts);
  const auto training = nlohmann::json::parse(o.training);  // named: items() must not outlive it
  for (const auto& [k, v] : training.items())
    c += " --set " + shell_quote(k + "=" + (v.is_string() ? v.get<std::string>() : v.dump()));
  if (o.subject_draw != ReproduceOptions{}.subject_draw) c += " --subject-draw " + tasks::to_string(o.subject_draw);
  return c + " --only " + key.id() + " --out .";
}

void check_record_of_grid(const RunRecord& r, const std::string& path, const std::string& task,
                          const GridSettings& grid) {
  auto have = run_defining_flags(r.command), want = run_defining_flags(run_command(task, grid, r.key));
  std::sort(have.begin(), have.end());  // the same flags in another order are the same run
  std::sort(want.begin(), want.end());
  if (r.command.empty())
    throw InputError(path + ": run record names no command, so nothing shows it is a run of this folder's "
                            "grid; delete it to run it here");
  if (have != want)
    throw InputError(fmt::format("{}: run record of another grid: made with {} where this folder's experiment.json "
                                 "gives {}; delete it to run it here, or move it to the folder it came from",
                                 path, missing_from(have, want), missing_from(want, have)));
  if (r.train_seed != train_seed(grid.seed, r.key.rep) || r.eval_seed != eval_seed(grid.seed, r.key.rep))
    throw InputError(fmt::format("{}: run record's seeds (train {}, eval {}) are not those of this folder's seed {} "
                                 "(train {}, eval {}); delete it to run it here",
                                 path, r.train_seed, r.eval_seed, grid.seed, train_seed(grid.seed, r.key.rep),
                                 eval_seed(grid.seed, r.key.rep)));
}

}  // namespace stablebc::experiments
