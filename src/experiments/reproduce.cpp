#include "stablebc/experiments/reproduce.h"

#include <fmt/format.h>
#include <torch/types.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <thread>
#include <utility>

#include "stablebc/datasets/csv_format.h"
#include "stablebc/common/atomic_file.h"
#include "stablebc/common/duration.h"
#include "stablebc/common/error.h"
#include "stablebc/common/folder_lock.h"
#include "stablebc/common/seed.h"
#include "stablebc/common/shell_quote.h"
#include "stablebc/experiments/blas_kernels.h"
#include "stablebc/experiments/code_version.h"
#include "stablebc/experiments/data_plan.h"
#include "stablebc/experiments/job_lists.h"
#include "stablebc/experiments/profile.h"
#include "stablebc/experiments/run_eta.h"
#include "stablebc/experiments/summary_report.h"

namespace stablebc::experiments {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

// Only an empty or missing folder, or one this tool made, can be --out.
void refuse_foreign_folder(const std::string& dir) {
  if (!fs::exists(dir) || fs::exists(dir + "/experiment.json")) return;
  if (!fs::is_directory(dir)) throw InputError(dir + " is a file; --out takes a folder");
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().filename() != FolderLock::kFileName)
      throw InputError(dir + " exists and is not a stablebc results folder; choose another --out");
}

// The folder belongs to one task and one set of run-defining settings: a
// finished record is only reused by a reproduction that would have made it.
// The marker keeps the latest grid too, so `reproduce --config DIR/experiment.json`
// repeats it.
void claim_folder(const ReproduceOptions& o, const std::string& task) {
  const std::string marker = o.out_dir + "/experiment.json";
  const auto settings = nlohmann::json::parse(reproduce_settings_json(task, o));
  if (fs::exists(marker)) {
    std::ifstream in(marker);
    nlohmann::json stored;
    try {
      stored = nlohmann::json::parse(in);
      stored.at("task").get<std::string>();
    } catch (const nlohmann::json::exception&) {
      throw InputError(marker + ": unreadable experiment marker; is " + o.out_dir + " a results folder?");
    }
    if (stored.at("task") != task)
      throw InputError(o.out_dir + " holds results of task '" + stored.at("task").get<std::string>() +
                       "', not '" + task + "'; choose another --out");
    // Folders from before a key existed were made with its default.
    const nlohmann::json before = {{"training", nlohmann::json::object()}, {"subject_draw", "with_replacement"}};
    const std::pair<const char*, const char*> keys[] = {{"seed", "--seed"},
                                                        {"epochs", "--epochs"},
                                                        {"rollouts", "--rollouts"},
                                                        {"training", "the training settings (--set)"},
                                                        {"subject_draw", "--subject-draw"}};
    for (const auto& [key, said] : keys) {
      const auto was = stored.contains(key) ? stored.at(key) : before.value(key, nlohmann::json());
      if (was != settings.at(key))
        throw InputError(fmt::format("{} holds results made with {} {}, this run asks for {}; "
                                     "choose another --out",
                                     o.out_dir, said, was.dump(), settings.at(key).dump()));
    }
    if (stored != settings) write_text_atomically(marker, settings.dump(2) + "\n");
    return;
  }
  refuse_foreign_folder(o.out_dir);  // again, now that we hold the lock
  write_text_atomically(marker, settings.dump(2) + "\n");
}

std::string record_path(const std::string& out, const RunKey& k) {
  return fmt::format("{}/runs/{}/demos{}_rep{}.json", out, k.algorithm, k.demos, k.rep);
}

// The task's work on a run's data, shared by the algorithms of its amount and
// repetition (the visual autoencoder): its folder under data/.
std::string prepared_name(const RunKey& k) { return fmt::format("demos{}_rep{}_prepared", k.demos, k.rep); }

// A run's data and training settings, its shared task work done (the visual autoencoder).
struct PreparedRun {
  RunData data;
  training::TrainRunConfig config;
  double seconds = 0;  ///< CPU seconds of the data and the task's work on it
};

PreparedRun prepare_run(const tasks::Task& task, const ReproduceOptions& o, const RunKey& key, const DataPlan& plan,
                        DataStore& store) {
  // The job's own work, not its wait for another's data. The thread's clock
  // is the whole cost because every job runs on one thread: each worker sets
  // torch (and with it OpenMP, which the MPPI expert uses) to one thread.
  TORCH_CHECK(torch::get_num_threads() == 1, "prepare_run: a job runs on one thread, this one on ",
              torch::get_num_threads());
  const double cpu_start = thread_cpu_seconds();
  PreparedRun p;
  p.data = plan.data(key, store);
  auto& config = p.config;
  config = task.train_config(key.algorithm);
  training::apply_config_json(config, o.training, "the reproduction's training settings");
  config.seed = train_seed(o.seed, key.rep);
  if (o.epochs > 0) config.trainer.epochs = o.epochs;
  config.trainer.log_every = 0;
  config.trainer.checkpoint_every = std::max<int64_t>(1, config.trainer.epochs / 8);
  config.out_dir = fmt::format("{}/runs/{}/demos{}_rep{}", o.out_dir, key.algorithm, key.demos, key.rep);
  config.resume = true;  // an interrupted training continues from its checkpoint
  {  // task work shared by the repetition's algorithms (the visual autoencoder)
    const std::string work = o.out_dir + "/data/" + prepared_name(key);
    const auto held = store.hold(work);
    store.adopt(work);
    task.prepare(config, p.data.demos, work, nullptr);
  }
  p.seconds = thread_cpu_seconds() - cpu_start;
  return p;
}

}  // namespace

std::string record_config(const std::string& config_json, const std::string& out_dir) {
  auto config = nlohmann::json::parse(config_json);
  const std::string prefix = out_dir + "/";
  for (auto& [key, value] : config.items())
    if (value.is_string() && value.get<std::string>().rfind(prefix, 0) == 0)
      value = value.get<std::string>().substr(prefix.size());
  return config.dump();
}

namespace {

RunRecord execute(const tasks::Task& task, const ReproduceOptions& o, const RunKey& key, const DataPlan& plan,
                  DataStore& store) {
  RunRecord r;
  r.task = task.name();
  r.key = key;
  r.train_seed = train_seed(o.seed, key.rep);
  r.eval_seed = eval_seed(o.seed, key.rep);
  r.command = run_command(task.name(), o, key);
  r.code = code_version();
  r.blas = blas_kernels();
  auto prepared = prepare_run(task, o, key, plan, store);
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
  for (int test : task.test_cases()) {
    tasks::EvalOptions eo;
    eo.test_case = test;
    eo.rollouts = o.rollouts;
    eo.seed = r.eval_seed;
    const auto res = task.evaluate(policy, eo);
    r.tests[test] = {res.mean, res.sem, static_cast<int64_t>(res.scores.size()), res.scores};
  }
  r.eval_seconds = seconds_since(eval_start);
  return r;
}

}  // namespace

std::string reproduce_settings_json(const std::string& task, const ReproduceOptions& o) {
  const nlohmann::json j = {{"task", task},
                            {"demos", o.demos},
                            {"reps", o.reps},
                            {"algorithms", o.algorithms},
                            {"seed", o.seed},
                            {"epochs", o.epochs},
                            {"rollouts", o.rollouts},
                            {"training", nlohmann::json::parse(o.training)},
                            {"subject_draw", tasks::to_string(o.subject_draw)}};
  return j.dump(2) + "\n";
}

namespace {

// Keys of config.json that say which run a record is, not how it trains.
const char* const kRunKeys[] = {"task", "algorithm", "loss", "loss_form", "seed", "encoder", "train_rows",
                                "validation_rows"};

// `text` as a JSON object; InputError naming `source` otherwise (`not_object`
// says what was expected).
nlohmann::json json_object(const std::string& text, const std::string& source, const char* not_object) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(fmt::format("{}: not JSON ({})", source, e.what()));
  }
  if (!j.is_object()) throw InputError(source + ": " + not_object);
  return j;
}

// The overlay as an object of settings; UsageError for keys that name the run.
nlohmann::json training_object(const std::string& text, const std::string& source) {
  const auto j = json_object(text, source, "training settings must be a JSON object");
  for (const char* key : kRunKeys)
    if (j.contains(key))
      throw UsageError(fmt::format("{}: '{}' names the run; it cannot be set for a whole reproduction", source, key));
  return j;
}

}  // namespace

std::string training_settings_from(const std::vector<std::string>& assignments, const std::string& base) {
  nlohmann::json j = training_object(base, "training settings");
  for (const auto& a : assignments) {
    const auto eq = a.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == a.size())
      throw UsageError("--set expects KEY=VALUE, got '" + a + "'");
    std::string key = a.substr(0, eq);
    const std::string value = a.substr(eq + 1);
    if (key == "lambda1") key = "lambda1_a2";
    else if (key == "lambda2" || key == "lambda") key = "lambda2_eig";
    nlohmann::json v = nlohmann::json::parse(value, nullptr, /*allow_exceptions=*/false);
    if (v.is_discarded()) {  // 128,128 -> [128, 128]; continuous -> "continuous"
      v = value;
      if (value.find(',') != std::string::npos) {
        nlohmann::json list = nlohmann::json::array();
        std::stringstream in(value);
        std::string part;
        bool numbers = true;
        while (std::getline(in, part, ',')) {
          auto x = nlohmann::json::parse(part, nullptr, false);
          if (x.is_discarded() || !x.is_number()) numbers = false;
          list.push_back(x);
        }
        if (numbers) v = list;
      }
    }
    j[key] = v;
  }
  return j.dump();
}

std::string apply_reproduce_settings(ReproduceOptions& o, const std::string& text, const std::string& source) {
  const auto j = json_object(text, source, "expected a JSON object of settings");
  std::string task;
  for (const auto& [key, value] : j.items()) {
    auto fail = [&](const char* expected) {
      return InputError(fmt::format("{}: key '{}' must be {}, got {}", source, key, expected, value.dump()));
    };
    auto positive_ints = [&] {
      if (!value.is_array() || value.empty()) throw fail("a list of positive integers");
      std::vector<int64_t> v;
      for (const auto& x : value) {
        if (!x.is_number_integer() || x.get<int64_t>() <= 0) throw fail("a list of positive integers");
        v.push_back(x.get<int64_t>());
      }
      return v;
    };
    auto count = [&](bool allow_zero) {
      if (!value.is_number_integer() || value.get<int64_t>() < (allow_zero ? 0 : 1))
        throw fail(allow_zero ? "an integer >= 0" : "a positive integer");
      return value.get<int64_t>();
    };
    if (key == "task") {
      if (!value.is_string()) throw fail("a task name");
      task = value.get<std::string>();
    } else if (key == "demos") {
      o.demos = positive_ints();
    } else if (key == "reps") {
      o.reps = count(false);
    } else if (key == "algorithms") {
      if (!value.is_array()) throw fail("a list of algorithm names");
      o.algorithms.clear();
      for (const auto& a : value) {
        if (!a.is_string()) throw fail("a list of algorithm names");
        o.algorithms.push_back(a.get<std::string>());
      }
    } else if (key == "seed") {
      if (!value.is_number_unsigned()) throw fail("a non-negative integer");
      o.seed = value.get<uint64_t>();
    } else if (key == "epochs") {
      o.epochs = count(true);
    } else if (key == "rollouts") {
      o.rollouts = count(true);
    } else if (key == "training") {
      o.training = training_object(value.dump(), source + ": key 'training'").dump();
    } else if (key == "subject_draw") {
      if (!value.is_string()) throw fail("with_replacement or without_replacement");
      try {
        o.subject_draw = tasks::parse_draw(value.get<std::string>());
      } catch (const UsageError&) {
        throw fail("with_replacement or without_replacement");
      }
    } else {
      throw InputError(fmt::format("{}: unknown key '{}'", source, key));
    }
  }
  return task;
}

uint64_t data_seed(uint64_t base, int64_t demos, int64_t rep) {
  return derive_seed(base, SeedPurpose::kRunData, {static_cast<uint64_t>(demos), static_cast<uint64_t>(rep)});
}
uint64_t train_seed(uint64_t base, int64_t rep) {
  return derive_seed(base, SeedPurpose::kRunTraining, {static_cast<uint64_t>(rep)});
}
uint64_t eval_seed(uint64_t base, int64_t rep) {
  return derive_seed(base, SeedPurpose::kRunEvaluation, {static_cast<uint64_t>(rep)});
}

namespace {

template <typename T>
std::string comma_list(const std::vector<T>& v) {
  std::string out;
  for (const auto& x : v) out += fmt::format("{}{}", out.empty() ? "" : ",", x);
  return out;
}

}  // namespace

std::string run_command(const std::string& task, const ReproduceOptions& o, const RunKey& key) {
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

void schedule_runs(std::vector<RunKey>& runs) {
  auto cost = [](const RunKey& k) { return algorithms::find_algorithm(k.algorithm).relative_cost; };
  std::stable_sort(runs.begin(), runs.end(), [&](const RunKey& a, const RunKey& b) {
    if (a.demos != b.demos) return a.demos < b.demos;
    return cost(a) > cost(b);
  });
}

std::vector<RunRecord> reproduce(const tasks::Task& task, const ReproduceOptions& o_in, std::ostream& log) {
  ReproduceOptions o = o_in;
  if (o.algorithms.empty()) o.algorithms = task.default_algorithms();
  // A run asked for twice is one run (two jobs must never train one folder).
  std::sort(o.demos.begin(), o.demos.end());
  o.demos.erase(std::unique(o.demos.begin(), o.demos.end()), o.demos.end());
  for (size_t i = 0; i < o.algorithms.size(); ++i)
    if (std::find(o.algorithms.begin(), o.algorithms.begin() + static_cast<std::ptrdiff_t>(i), o.algorithms[i]) !=
        o.algorithms.begin() + static_cast<std::ptrdiff_t>(i))
      o.algorithms.erase(o.algorithms.begin() + static_cast<std::ptrdiff_t>(i--));
  if (o.rollouts <= 0) o.rollouts = task.default_rollouts();
  o.training = training_object(o.training, "training settings").dump();  // canonical: the marker compares it
  std::map<std::string, std::unique_ptr<DataPlan>> plans;
  for (const auto& a : o.algorithms) {
    plans[a] = make_data_plan(task, task.algorithm(a), o.demos, o.seed, o.epochs, o.subject_draw);
    auto check = task.train_config(a);  // a bad value stops the reproduction before its first run
    training::apply_config_json(check, o.training, "training settings");
  }
  if (o.demos.empty() || o.reps <= 0) throw UsageError("reproduce: need at least one demo count and rep");
  constexpr int64_t kMaxRuns = 1000000;  // far beyond any grid; keeps the plan in memory
  if (o.reps > kMaxRuns || static_cast<int64_t>(o.demos.size() * o.algorithms.size()) * o.reps > kMaxRuns)
    throw UsageError(fmt::format("reproduce: --reps {} with {} demo counts and {} algorithms is more "
                                 "than {} runs", o.reps, o.demos.size(), o.algorithms.size(), kMaxRuns));
  if (!o.shared_data.empty()) {  // its data must be what this grid would collect: same task, same seed
    const auto marker = o.shared_data + "/experiment.json";
    std::ifstream in(marker);
    const auto shared = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (!in || shared.is_discarded() || !shared.is_object())
      throw InputError(o.shared_data + " is not a stablebc results folder to share data from (no readable experiment.json)");
    if (shared.value("task", "") != task.name() || shared.value("seed", nlohmann::json()) != nlohmann::json(o.seed))
      throw InputError(fmt::format("{} holds data of task '{}' with seed {}; this grid is task '{}' with seed {}",
                                   o.shared_data, shared.value("task", ""), shared.value("seed", nlohmann::json()).dump(),
                                   task.name(), o.seed));
  }
  // --only: single runs of this grid, each named as in the records' paths.
  std::vector<RunKey> only;
  for (const auto& id : o.only) {
    RunKey key;
    const auto slash = id.find('/');
    long long d = 0, r = 0;
    char tail = 0;
    if (slash == std::string::npos ||
        std::sscanf(id.c_str() + slash + 1, "demos%lld_rep%lld%c", &d, &r, &tail) != 2)
      throw UsageError("--only expects ALGORITHM/demosD_repR (e.g. stable_bc/demos5_rep3), got '" + id + "'");
    key = {id.substr(0, slash), d, r};
    const bool in_grid = std::find(o.algorithms.begin(), o.algorithms.end(), key.algorithm) != o.algorithms.end() &&
                         std::find(o.demos.begin(), o.demos.end(), key.demos) != o.demos.end() && key.rep >= 0 &&
                         key.rep < o.reps;
    if (!in_grid) throw UsageError("--only " + id + " is not a run of this grid");
    only.push_back(key);
  }
  if (o.data_only && only.empty()) throw UsageError("--data-only needs --only: the runs whose data to make");
  refuse_foreign_folder(o.out_dir);  // before the lock, which would leave a file in it
  // The single-run jobs of a job list share the folder; a whole reproduction owns it.
  const FolderLock owner(o.out_dir, "stablebc reproduce --task " + task.name(),
                         only.empty() ? FolderLock::Mode::kExclusive : FolderLock::Mode::kShared);
  claim_folder(o, task.name());

  // Every run, the finished ones read back (a corrupt record stops the run with its name).
  std::vector<RunKey> todo;
  std::vector<RunRecord> records;
  auto wanted = [&](const RunKey& k) {
    return only.empty() || std::any_of(only.begin(), only.end(), [&](const RunKey& x) {
             return x.algorithm == k.algorithm && x.demos == k.demos && x.rep == k.rep;
           });
  };
  for (int64_t demos : o.demos)
    for (int64_t rep = 0; rep < o.reps; ++rep)
      for (const auto& alg : o.algorithms) {
        RunKey key{alg, demos, rep};
        if (!wanted(key)) continue;
        const auto path = record_path(o.out_dir, key);
        if (fs::exists(path)) records.push_back(load_record(path, task.name(), key));
        else todo.push_back(key);
      }
  schedule_runs(todo);
  if (!o.emit_jobs.empty()) {
    write_job_lists(task, o, todo, plans, log);
    return records;
  }
  if (o.data_only) {
    std::mutex log_mu;
    DataStore store(o.out_dir, log, log_mu, o.shared_data);
    torch::set_num_threads(1);
    for (const auto& key : todo) {
      const auto start = Clock::now();
      prepare_run(task, o, key, *plans.at(key.algorithm), store);
      log << fmt::format("[reproduce] data of {} ready ({:.0f}s)\n", key.id(), seconds_since(start));
    }
    return records;
  }
  const size_t total = todo.size() + records.size();
  const int jobs = std::max(1, o.jobs > 0 ? o.jobs : static_cast<int>(std::thread::hardware_concurrency()));
  log << fmt::format("[reproduce] task {}: {} runs ({} already finished, {} to do) in {}, {} parallel jobs\n",
                     task.name(), total, records.size(), todo.size(), o.out_dir, jobs);
  log.flush();

  const size_t finished_before = records.size();
  std::mutex mu;
  DataStore store(o.out_dir, log, mu, o.shared_data);
  std::atomic<size_t> next{0};
  size_t done = 0, running = 0;
  std::exception_ptr failure;
  const auto start = Clock::now();
  // The ETA weighs the runs by their estimated cost (the cheap amounts go
  // first, so the time per run done so far would promise too much) and
  // counts apart the items still to make: an item is what the first run of
  // it pays for, the data or, where the task trains an encoder on it (per
  // amount and repetition, the costlier part), the encoder.
  const auto eta_item = [&](const RunKey& k) {
    return task.info().trains_encoder ? prepared_name(k) : plans.at(k.algorithm)->data_id(k);
  };
  RunEta eta(jobs);
  for (const auto& r : records) eta.data_present(eta_item(r.key));
  for (const auto& key : todo)
    eta.planned(eta_item(key), estimated_run_seconds(task.name(), key.algorithm, key.demos));
  auto worker = [&] {
    torch::set_num_threads(1);  // one core per job: the runs are the parallelism
    while (true) {
      const size_t i = next++;
      {
        std::lock_guard<std::mutex> lock(mu);
        if (failure || i >= todo.size()) return;
        ++running;
      }
      try {
        auto record = execute(task, o, todo[i], *plans.at(todo[i].algorithm), store);
        save_record(record, record_path(o.out_dir, todo[i]));
        std::lock_guard<std::mutex> lock(mu);
        --running;
        ++done;
        eta.finished(eta_item(todo[i]),
                     estimated_run_seconds(task.name(), todo[i].algorithm, todo[i].demos),
                     record.train_seconds + record.eval_seconds, record.collect_seconds);
        std::string metrics;
        for (const auto& [test, m] : record.tests) metrics += fmt::format(" t{} {:.2f}", test, m.mean);
        const size_t data_left = eta.data_left();
        const double seconds_left = eta.seconds_left();
        log << fmt::format("[reproduce] {}/{} done, {} running, {} left | {} elapsed, eta {}{} | {} "
                           "({:.0f}s):{}\n",
                           finished_before + done, total, running, todo.size() - done - running,
                           format_duration(seconds_since(start)), format_duration(seconds_left),
                           data_left ? fmt::format(" ({} data item{} to make)", data_left, data_left == 1 ? "" : "s")
                                     : "",
                           todo[i].id(), record.train_seconds + record.eval_seconds, metrics);
        log.flush();
        if (o.on_run) o.on_run(record, seconds_left);
        records.push_back(std::move(record));
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        --running;
        if (!failure) failure = std::current_exception();
        return;
      }
    }
  };
  std::vector<std::thread> threads;
  for (int j = 0; j < std::min<int>(jobs, static_cast<int>(std::max<size_t>(todo.size(), 1))); ++j)
    threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);
  if (!only.empty()) return records;  // one job of several: the summary is the gathering run's

  const auto rows = summarize(records);
  write_text_atomically(o.out_dir + "/summary.csv", summary_csv(rows));
  const std::string markdown = summary_markdown(task, rows, records);
  write_text_atomically(o.out_dir + "/summary.md", markdown);
  const std::string figure = o.out_dir + "/figures/" + task.name() + "_vs_demos.png";
  plot_summary(task, rows, o.paper_curve, figure);
  log << "\n" << markdown << "\n";
  log << fmt::format("[reproduce] finished in {}: {}/summary.csv, {}/summary.md, {}\n",
                     format_duration(seconds_since(start)), o.out_dir, o.out_dir, figure);
  return records;
}

}  // namespace stablebc::experiments
