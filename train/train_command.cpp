// `stablebc train`: train a policy on a dataset file and write a deployable
// TorchScript policy, a checkpoint, the resolved config and the loss curve.
// With --task, the task's policy and training settings apply; --config FILE
// (a run's config.json) goes over them, and any flag given on the command
// line over both.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <iostream>
#include <map>
#include <memory>
#include <vector>

#include "stablebc/datasets/csv_format.h"
#include "stablebc/sources/data_source.h"
#include "src/cli/cli_support.h"
#include "src/cli/commands.h"
#include "stablebc/algorithms/algorithm.h"
#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/common/folder_lock.h"
#include "stablebc/tasks/task.h"
#include "stablebc/training/train_run.h"

namespace stablebc::cli {
namespace {

struct TrainArgs {
  std::string task, data, out = "results/train", autoencoder, config;
  std::string alg = "bc", ccil_dynamics = "known";
  std::string subject_draw = tasks::to_string(tasks::Draw::kWithReplacement);
  bool resume = false, model_based = false;
  int64_t demos = 0, seconds = 0;
  std::vector<std::string> exports;  ///< deployable forms beside policy.pt
  DataFileArgs file;
  // The training settings' flags (training/train_settings.h), by config.json key.
  std::map<std::string, std::string> values;
  std::map<std::string, CLI::Option*> options;
  CLI::Option* alg_option = nullptr;
  bool given(const std::string& key) const { return options.at(key)->count() > 0; }
};

// A --config file: its text, and the task and algorithm it names.
struct ConfigFile {
  std::string text, task, algorithm;
};

ConfigFile read_config(const std::string& path) {
  ConfigFile f;
  f.text = read_text_file(path);
  // The library's reader, over a blank config: what it leaves in task and
  // algorithm is what the file names (it checks the whole file on the way).
  training::TrainRunConfig named;
  named.task.clear();
  training::apply_config_json(named, f.text, path);
  f.task = named.task;
  f.algorithm = named.algorithm;
  return f;
}

// Settings in three layers: the task's defaults (or the library's) for the
// algorithm, then the --config file, then the flags given on the command
// line, each read by the settings' one schema.
training::TrainRunConfig resolve(const TrainArgs& a, const tasks::Task* task, const std::string& alg,
                                 const ConfigFile* file) {
  training::TrainRunConfig c;
  if (task) {
    c = task->train_config(alg);
  } else {
    // Without a task only an algorithm that trains on the data as it is.
    const auto& plain = algorithms::find_algorithm(alg);
    if (plain.transform || plain.adjust || plain.data != algorithms::DataSource::kDemonstrations)
      throw UsageError("--alg " + alg + " needs a --task (without one: bc or stable_bc)");
    plain.configure(c);
  }
  if (file) {
    training::apply_config_json(c, file->text, a.config);
    // The algorithm trained (the flag's, or the learned-dynamics variant) over the file's name.
    if (alg != file->algorithm) (task ? task->algorithm(alg) : algorithms::find_algorithm(alg)).configure(c);
  }
  for (const auto& flag : training::setting_flags())
    if (a.given(flag.key)) training::apply_flag(c, flag, flag.is_switch ? "" : a.values.at(flag.key));
  c.resume = a.resume;
  c.out_dir = a.out;
  return c;
}

void run_train(TrainArgs a) {
  std::unique_ptr<ConfigFile> file;
  if (!a.config.empty()) file = std::make_unique<ConfigFile>(read_config(a.config));
  std::string task_name = a.task;
  if (file && !file->task.empty() && file->task != "generic") {
    if (!a.task.empty() && a.task != file->task)
      throw UsageError(fmt::format("--task {} contradicts {}, which is for task '{}'", a.task, a.config, file->task));
    task_name = file->task;
  }
  std::string alg = a.alg;
  if (file && a.alg_option->count() == 0 && !file->algorithm.empty()) alg = file->algorithm;
  alg = algorithms::with_ccil_dynamics(alg, a.ccil_dynamics);
  const auto task = task_name.empty() ? nullptr : tasks::make_task(task_name);
  auto config = resolve(a, task.get(), alg, file.get());
  if (!a.autoencoder.empty()) {
    if (!task || !task->info().trains_encoder) throw UsageError("--autoencoder is for --task visual");
    config.encoder_path = a.autoencoder;
  }
  // One writer per training folder: a second train (or a reproduction) into it is refused.
  const FolderLock owner(a.out, "stablebc train --out " + a.out);
  const auto* algorithm = task ? &task->algorithm(alg) : nullptr;
  datasets::Dataset data;
  if (algorithm && algorithm->data == algorithms::DataSource::kOwnRounds) {
    // e.g. DART: its own noise-injected rounds of expert data, kept beside the policy.
    if (!a.data.empty()) throw UsageError("--alg " + alg + " collects its own data: drop --data, give --demos N");
    if (a.demos <= 0) throw UsageError("--alg " + alg + " collects its own data: give --demos N");
    const auto* rounds = task->round_collection();
    if (!rounds) throw UsageError("task " + task->name() + " cannot collect the rounds that --alg " + alg + " needs");
    // The learners train as long as the policy when --epochs or the file says so.
    const int64_t learner_epochs = a.given("epochs") || file ? config.trainer.epochs : 0;
    data = rounds->collect_rounds(rounds->rounds_for(a.demos), config.seed, a.out + "/" + alg, learner_epochs,
                                  &std::cout);
    datasets::save_csv(data, a.out + "/" + alg + "_data.csv");
    std::cout << fmt::format("{} data: {} rows, {} episodes -> {}/{}_data.csv\n", alg, data.size(),
                             data.num_episodes(), a.out, alg);
  } else {
    if (a.data.empty()) throw UsageError("--data is required (a dataset file: CSV, rows-json or HDF5)");
    auto loaded = load_data_file(data_source(a.data, a.file, a.demos),
                                     task ? task->csv_options() : datasets::CsvLoadOptions{});
    data = std::move(loaded.data);
    config.data_origin = loaded.origin_json;
    if (task) task->validate_data(data, a.data);
    std::cout << fmt::format("loaded {} ({}): {} rows, {} episodes, nx={} ny={} nu={}\n", a.data,
                             sources::to_string(loaded.format), data.size(), data.num_episodes(), data.nx(),
                             data.ny(), data.nu());
    if (a.seconds > 0) {  // e.g. air hockey: 15 s of a player's rows, drawn as the reference does
      const auto* subjects = task ? task->subject_recordings() : nullptr;
      if (!subjects) throw UsageError("--seconds is for --task air_hockey (its players' recordings)");
      data = subjects->take_amount({data}, a.seconds, config.seed, tasks::parse_draw(a.subject_draw), a.data);
      std::cout << fmt::format("drew {} s of data: {} rows\n", a.seconds, data.size());
    }
  }
  if (task) {
    task->prepare(config, data, a.out, &std::cout);  // on the demonstrations, as the runner: e.g. the autoencoder
    data = task->training_data(alg, data, config.seed);
    std::cout << fmt::format("task {}, algorithm {}: {} training rows\n", task->name(), alg, data.size());
  }
  const auto result = training::run_training(config, data, &std::cout);
  const auto& last = result.history.back();
  std::cout << fmt::format("final loss {:.5g} (mse {:.5g}); wrote {} and {}/loss_curve.csv\n",
                           last.total, last.mse, result.policy_path, config.out_dir);
  for (const auto& format : a.exports)
    write_deployable(result.policy_path, format, config.out_dir + (format == "onnx" ? "/policy.onnx" : "/policy.sbcw"));
}

}  // namespace

void add_train_command(CLI::App& app) {
  auto a = std::make_shared<TrainArgs>();
  auto* cmd = app.add_subcommand("train", "Train a BC or Stable-BC policy on a dataset");
  cmd->add_option("--data", a->data,
                  "Dataset file: CSV (episode,t,x0..,y0..,u0..), rows-json or HDF5 (robomimic, D4RL, Minari)");
  add_data_file_options(*cmd, a->file);
  cmd->add_option("--autoencoder", a->autoencoder,
                  "Visual: a trained autoencoder.pt to reuse (default: train one into OUT)");
  cmd->add_option("--seconds", a->seconds, "Air hockey: train on this many seconds of the data's rows (20 Hz)")
      ->check(positive());
  cmd->add_option("--subject-draw", a->subject_draw,
                  "With --seconds: rows drawn with_replacement (the reference) or without_replacement")
      ->check(CLI::IsMember({"with_replacement", "without_replacement"}))->capture_default_str();
  cmd->add_option("--demos", a->demos,
                  "With --data: train on the file's first N demonstrations; for algorithms that collect their own "
                  "data (dart): how many to collect")
      ->check(positive());
  cmd->add_option("--task", a->task, "Apply a paper task's policy and training settings")
      ->check(CLI::IsMember(tasks::task_list()));
  std::string alg_help = "Algorithm (bc and stable_bc need no --task; the others a task that offers them):";
  for (const auto& alg : algorithms::all_algorithms()) alg_help += "\n  " + alg.name + ": " + alg.description;
  a->alg_option = cmd->add_option("--alg", a->alg, alg_help)->capture_default_str();
  cmd->add_option("--config", a->config,
                  "Settings as JSON (a run's config.json); flags given here override them");
  cmd->add_option("--ccil-dynamics", a->ccil_dynamics,
                  "With --alg ccil or ccil_stable_bc: known dynamics (the reference) or a learned model")
      ->check(CLI::IsMember({"known", "learned"}))->capture_default_str();
  // One flag per training setting, from the settings' schema; their values
  // are checked there, so a flag and a config file refuse the same things.
  for (const auto& flag : training::setting_flags()) {
    if (flag.is_switch) {
      a->options[flag.key] = cmd->add_flag(flag.flag, a->model_based, flag.help);
    } else {
      a->options[flag.key] = cmd->add_option(flag.flag, a->values[flag.key], flag.help)
                                 ->default_str(flag.default_text)
                                 ->type_name(flag.type_name);
    }
  }
  cmd->add_flag("--resume", a->resume, "Continue from OUT/checkpoint.pt if it exists");
  cmd->add_option("--export", a->exports,
                  "Also write the policy as onnx (OUT/policy.onnx) and/or runtime (OUT/policy.sbcw); "
                  "comma-separated")
      ->delimiter(',')
      ->check(CLI::IsMember(export_formats()));
  cmd->add_option("--out", a->out, "Output folder")->check(output_path())->capture_default_str();
  cmd->callback([a] { run_train(*a); });
}

}  // namespace stablebc::cli
