#include "stablebc/experiments/reproduce.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <algorithm>
#include <atomic>
#include <chrono>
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

#include "stablebc/datasets/csv_format.h"
#include "stablebc/common/atomic_file.h"
#include "stablebc/common/duration.h"
#include "stablebc/common/error.h"
#include "stablebc/common/folder_lock.h"
#include "stablebc/experiments/summary_report.h"

namespace stablebc::experiments {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

uint64_t mix(uint64_t a, uint64_t b) {  // splitmix64 of a combined with b
  uint64_t z = a * 0x9e3779b97f4a7c15ull + b + 0x632be59bd9b4e019ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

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
void claim_folder(const ReproduceOptions& o, const std::string& task) {
  const std::string marker = o.out_dir + "/experiment.json";
  const nlohmann::json settings = {
      {"task", task}, {"seed", o.seed}, {"epochs", o.epochs}, {"rollouts", o.rollouts}};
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
    for (const char* key : {"seed", "epochs", "rollouts"})
      if (stored.value(key, nlohmann::json()) != settings.at(key))
        throw InputError(fmt::format("{} holds results made with --{} {}, this run asks for {}; "
                                     "choose another --out",
                                     o.out_dir, key, stored.value(key, nlohmann::json()).dump(),
                                     settings.at(key).dump()));
    return;
  }
  refuse_foreign_folder(o.out_dir);  // again, now that we hold the lock
  write_text_atomically(marker, settings.dump(2) + "\n");
}

std::string record_path(const std::string& out, const RunKey& k) {
  return fmt::format("{}/runs/{}/demos{}_rep{}.json", out, k.algorithm, k.demos, k.rep);
}

// One lock per data file: jobs that need the same pool wait for the one
// that collects it instead of collecting it twice.
class DataLocks {
 public:
  std::shared_ptr<std::mutex> lock_for(const std::string& path) {
    std::lock_guard<std::mutex> lock(mu_);
    auto& m = locks_[path];
    if (!m) m = std::make_shared<std::mutex>();
    return m;
  }

 private:
  std::mutex mu_;
  std::map<std::string, std::shared_ptr<std::mutex>> locks_;
};

struct RunData {
  datasets::Dataset demos;
  uint64_t seed = 0;
  double seconds = 0;
};

// The run's demonstrations. Plain tasks collect per (demos, rep); tasks whose
// demonstrations are nested collect the largest count once per repetition
// and every run takes its first episodes; algorithms that collect their own
// data (DART) do the same with rounds at the requested demo counts.
RunData run_data(const tasks::Task& task, const ReproduceOptions& o, const RunKey& key, DataLocks& locks,
                 std::ostream& log, std::mutex& log_mu) {
  RunData d;
  const auto start = Clock::now();
  if (task.subjects() > 0) {
    // One recording per subject, shared by every run that uses it.
    datasets::Dataset pooled;
    for (int64_t subject : task.subjects_for(key.demos, key.rep)) {
      const std::string path = fmt::format("{}/data/subject{}.csv", o.out_dir, subject + 1);
      auto lock = locks.lock_for(path);
      std::lock_guard<std::mutex> guard(*lock);
      datasets::Dataset recording;
      if (fs::exists(path)) {
        recording = datasets::load_csv(path, task.csv_options());
      } else {
        {
          std::lock_guard<std::mutex> l(log_mu);
          log << fmt::format("[reproduce] recording subject {} for {}\n", subject + 1, key.id());
          log.flush();
        }
        std::ostringstream report;
        recording = task.collect_subject(subject, data_seed(o.seed, 0, subject), &report);
        datasets::save_csv(recording, path);
        write_text_atomically(fmt::format("{}/data/subject{}_report.txt", o.out_dir, subject + 1), report.str());
      }
      if (pooled.size() > 0) {  // keep episode ids unique across subjects (rallies, not people, repeat)
        const int64_t offset = *std::max_element(pooled.episode.begin(), pooled.episode.end()) + 1;
        for (auto& e : recording.episode) e += offset;
        pooled = datasets::concat(pooled, recording);
      } else {
        pooled = recording;
      }
    }
    d.seed = data_seed(o.seed, key.demos, key.rep);
    d.demos = task.take_amount(pooled, key.demos, d.seed, o.out_dir + "/data");
    d.seconds = seconds_since(start);
    return d;
  }
  const bool own = task.collects_own_data(key.algorithm);
  if (!own && !task.nested_demos()) {
    d.seed = data_seed(o.seed, key.demos, key.rep);
    const std::string path = fmt::format("{}/data/demos{}_rep{}.csv", o.out_dir, key.demos, key.rep);
    auto lock = locks.lock_for(path);
    std::lock_guard<std::mutex> guard(*lock);
    if (fs::exists(path)) {
      d.demos = datasets::load_csv(path, task.csv_options());
    } else {
      d.demos = task.collect(key.demos, d.seed, nullptr);
      datasets::save_csv(d.demos, path);
    }
    d.seconds = seconds_since(start);
    return d;
  }
  std::vector<int64_t> rounds = o.demos;
  std::sort(rounds.begin(), rounds.end());
  rounds.erase(std::unique(rounds.begin(), rounds.end()), rounds.end());
  std::string name = "expert";
  if (own) {
    name = key.algorithm + "_rounds";
    for (size_t i = 0; i < rounds.size(); ++i) name += (i ? "-" : "") + std::to_string(rounds[i]);
  }
  d.seed = data_seed(o.seed, 0, key.rep) ^ (own ? 0xda27ull : 0ull);
  const std::string path = fmt::format("{}/data/{}_rep{}.csv", o.out_dir, name, key.rep);
  auto lock = locks.lock_for(path);
  std::lock_guard<std::mutex> guard(*lock);
  datasets::Dataset pool;
  if (fs::exists(path)) pool = datasets::load_csv(path, task.csv_options());
  if (!pool.x.defined() || pool.num_episodes() < key.demos) {
    {
      std::lock_guard<std::mutex> l(log_mu);
      log << fmt::format("[reproduce] collecting {} data of rep {} ({} demonstrations) for {}\n", name, key.rep,
                         rounds.back(), key.id());
      log.flush();
    }
    pool = own ? task.collect_own(key.algorithm, rounds, d.seed,
                                  fmt::format("{}/data/{}_rep{}_work", o.out_dir, name, key.rep), o.epochs,
                                  nullptr)
               : task.collect(rounds.back(), d.seed, nullptr);
    datasets::save_csv(pool, path);
    std::lock_guard<std::mutex> l(log_mu);
    log << fmt::format("[reproduce] collected {} ({:.0f} s)\n", path, seconds_since(start));
    log.flush();
  }
  d.demos = datasets::first_episodes(pool, key.demos);
  d.seconds = seconds_since(start);
  return d;
}

RunRecord execute(const tasks::Task& task, const ReproduceOptions& o, const RunKey& key, DataLocks& locks,
                  std::ostream& log, std::mutex& log_mu) {
  RunRecord r;
  r.task = task.name();
  r.key = key;
  r.train_seed = train_seed(o.seed, key.rep);
  r.eval_seed = eval_seed(o.seed, key.rep);
  const auto run = run_data(task, o, key, locks, log, log_mu);
  r.data_seed = run.seed;
  r.collect_seconds = run.seconds;
  const auto& demos = run.demos;

  auto config = task.train_config(key.algorithm);
  config.seed = r.train_seed;
  if (o.epochs > 0) config.trainer.epochs = o.epochs;
  config.trainer.log_every = 0;
  config.trainer.checkpoint_every = std::max<int64_t>(1, config.trainer.epochs / 8);
  config.out_dir = fmt::format("{}/runs/{}/demos{}_rep{}", o.out_dir, key.algorithm, key.demos, key.rep);
  config.resume = true;  // an interrupted training continues from its checkpoint
  {  // task work shared by the repetition's algorithms (the visual autoencoder)
    const std::string work = fmt::format("{}/data/demos{}_rep{}_prepared", o.out_dir, key.demos, key.rep);
    auto lock = locks.lock_for(work);
    std::lock_guard<std::mutex> guard(*lock);
    task.prepare(config, demos, work, nullptr);
  }
  const auto train_start = Clock::now();
  const auto data = task.training_data(key.algorithm, demos, r.data_seed ^ 0xa5a5);
  const auto trained = training::run_training(config, data, nullptr);
  r.train_seconds = seconds_since(train_start);
  r.train_rows = data.size();
  r.final_loss = trained.history.back().total;
  r.config_json = trained.config_json;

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

uint64_t data_seed(uint64_t base, int64_t demos, int64_t rep) {
  return mix(mix(base, 0xda7a), static_cast<uint64_t>(demos) * 1000 + static_cast<uint64_t>(rep));
}
uint64_t train_seed(uint64_t base, int64_t rep) { return mix(mix(base, 0x7a1), static_cast<uint64_t>(rep)); }
uint64_t eval_seed(uint64_t base, int64_t rep) { return mix(mix(base, 0xe7a1), static_cast<uint64_t>(rep)); }

std::vector<RunRecord> reproduce(const tasks::Task& task, const ReproduceOptions& o_in, std::ostream& log) {
  ReproduceOptions o = o_in;
  if (o.algorithms.empty()) o.algorithms = task.default_algorithms();
  if (o.rollouts <= 0) o.rollouts = task.default_rollouts();
  for (const auto& a : o.algorithms) task.check_algorithm(a);
  if (o.demos.empty() || o.reps <= 0) throw UsageError("reproduce: need at least one demo count and rep");
  constexpr int64_t kMaxRuns = 1000000;  // far beyond any grid; keeps the plan in memory
  if (o.reps > kMaxRuns || static_cast<int64_t>(o.demos.size() * o.algorithms.size()) * o.reps > kMaxRuns)
    throw UsageError(fmt::format("reproduce: --reps {} with {} demo counts and {} algorithms is more "
                                 "than {} runs", o.reps, o.demos.size(), o.algorithms.size(), kMaxRuns));
  refuse_foreign_folder(o.out_dir);  // before the lock, which would leave a file in it
  const FolderLock owner(o.out_dir, "stablebc reproduce --task " + task.name());
  claim_folder(o, task.name());

  // Every run, the finished ones read back (a corrupt record stops the run with its name).
  std::vector<RunKey> todo;
  std::vector<RunRecord> records;
  for (int64_t demos : o.demos)
    for (int64_t rep = 0; rep < o.reps; ++rep)
      for (const auto& alg : o.algorithms) {
        RunKey key{alg, demos, rep};
        const auto path = record_path(o.out_dir, key);
        if (fs::exists(path)) records.push_back(load_record(path, task.name(), key));
        else todo.push_back(key);
      }
  // Longest runs first (more demonstrations, then the Stable-BC losses), so the
  // last job to finish is a short one and no core idles through a long tail.
  auto cost_rank = [](const RunKey& k) {
    const bool stable = k.algorithm.find("stable_bc") != std::string::npos;
    return std::make_pair(k.demos, stable ? 1 : 0);
  };
  std::stable_sort(todo.begin(), todo.end(),
                   [&](const RunKey& a, const RunKey& b) { return cost_rank(a) > cost_rank(b); });
  const size_t total = todo.size() + records.size();
  const int jobs = std::max(1, o.jobs > 0 ? o.jobs : static_cast<int>(std::thread::hardware_concurrency()));
  log << fmt::format("[reproduce] task {}: {} runs ({} already finished, {} to do) in {}, {} parallel jobs\n",
                     task.name(), total, records.size(), todo.size(), o.out_dir, jobs);
  log.flush();

  const size_t finished_before = records.size();
  DataLocks locks;
  std::mutex mu;
  std::atomic<size_t> next{0};
  size_t done = 0, running = 0;
  std::exception_ptr failure;
  const auto start = Clock::now();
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
        auto record = execute(task, o, todo[i], locks, log, mu);
        save_record(record, record_path(o.out_dir, todo[i]));
        std::lock_guard<std::mutex> lock(mu);
        --running;
        ++done;
        const double elapsed = seconds_since(start);
        const double eta = elapsed / static_cast<double>(done) * static_cast<double>(todo.size() - done);
        std::string metrics;
        for (const auto& [test, m] : record.tests) metrics += fmt::format(" t{} {:.2f}", test, m.mean);
        log << fmt::format("[reproduce] {}/{} done, {} running, {} left | {} elapsed, eta {} | {} "
                           "({:.0f}s):{}\n",
                           finished_before + done, total, running, todo.size() - done - running,
                           format_duration(elapsed), format_duration(eta), todo[i].id(),
                           record.train_seconds + record.eval_seconds, metrics);
        log.flush();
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
