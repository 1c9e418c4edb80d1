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

#include "stablebc/datasets/csv_format.h"
#include "src/cli/cli_support.h"
#include "src/cli/commands.h"
#include "stablebc/algorithms/algorithm.h"
#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/tasks/task.h"
#include "stablebc/training/train_run.h"

namespace stablebc::cli {
namespace {

// The generic settings (no --task): the library's defaults, named once in
// training/train_run.h and training/trainer.h.
const training::TrainRunConfig& generic_defaults() {
  static const training::TrainRunConfig c;
  return c;
}

std::string join(const std::vector<int64_t>& v) {
  std::string s;
  for (auto x : v) s += (s.empty() ? "" : ",") + std::to_string(x);
  return s;
}

struct TrainArgs {
  std::string task, data, out = "results/train", autoencoder, config;
  std::string alg = "bc", dynamics = generic_defaults().dynamics, ccil_dynamics = "known";
  std::string hidden = join(generic_defaults().hidden);
  std::string activation = models::to_string(generic_defaults().activation);
  std::string normalization = training::to_string(generic_defaults().normalization);
  std::string reduction = loss::to_string(generic_defaults().trainer.loss.eigen.reduction);
  std::string stability = loss::to_string(generic_defaults().trainer.loss.eigen.stability);
  std::string subject_draw = tasks::to_string(tasks::Draw::kWithReplacement);
  double stability_dt = generic_defaults().trainer.loss.eigen.dt, margin = generic_defaults().trainer.loss.eigen.margin;
  bool model_based = generic_defaults().model_based, resume = false;
  double lambda1 = generic_defaults().trainer.loss.lambda_a2, lambda2 = generic_defaults().trainer.loss.lambda_eig;
  double lr = generic_defaults().trainer.lr, weight_decay = generic_defaults().trainer.weight_decay;
  double val_fraction = generic_defaults().val_fraction;
  int64_t epochs = generic_defaults().trainer.epochs, batch_size = generic_defaults().trainer.batch_size;
  int64_t log_every = generic_defaults().trainer.log_every;
  int64_t checkpoint_every = generic_defaults().trainer.checkpoint_every, demos = 0, seconds = 0;
  uint64_t seed = generic_defaults().seed;
  std::map<std::string, CLI::Option*> flags;  // to tell given flags from defaults
  bool given(const std::string& name) const { return flags.at(name)->count() > 0; }
};

// A --config file: its text, and the task and algorithm it names.
struct ConfigFile {
  std::string text, task, algorithm;
};

ConfigFile read_config(const std::string& path) {
  ConfigFile f;
  f.text = read_text_file(path);
  // The library's reader, over a blank config: what it leaves in task and
  // label is what the file names (it checks the whole file on the way).
  training::TrainRunConfig named;
  named.task.clear();
  training::apply_config_json(named, f.text, path);
  f.task = named.task;
  f.algorithm = named.algorithm_label;
  return f;
}

// Settings in three layers: the task's defaults (or the library's) for the
// algorithm, then the --config file, then the flags given on the command line.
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
    if (alg != file->algorithm) {
      if (task) {
        task->algorithm(alg).configure(c);
      } else {
        algorithms::find_algorithm(alg).configure(c);
      }
    }
  }
  // Without a task or a file every default applies; otherwise only what the user gave.
  auto use = [&](const char* name) { return (!task && !file) || a.given(name); };
  if (use("--dynamics")) c.dynamics = a.dynamics;
  if (use("--model-based")) c.model_based = a.model_based;
  if (use("--hidden")) c.hidden = parse_int_list(a.hidden, "--hidden");
  if (use("--activation")) c.activation = models::parse_activation(a.activation);
  if (use("--normalize")) {
    c.normalization = training::parse_normalization(a.normalization);
    if (file || task) {
      c.input_mean.clear();
      c.input_std.clear();
    }
  }
  if (use("--reduction")) c.trainer.loss.eigen.reduction = loss::parse_reduction(a.reduction);
  if (use("--stability")) c.trainer.loss.eigen.stability = loss::parse_stability(a.stability);
  if (use("--stability-dt")) c.trainer.loss.eigen.dt = a.stability_dt;
  if (use("--margin")) c.trainer.loss.eigen.margin = a.margin;
  if (use("--lambda1")) c.trainer.loss.lambda_a2 = a.lambda1;
  if (use("--lambda2")) c.trainer.loss.lambda_eig = a.lambda2;
  if (use("--lr")) c.trainer.lr = a.lr;
  if (use("--weight-decay")) c.trainer.weight_decay = a.weight_decay;
  if (use("--epochs")) c.trainer.epochs = a.epochs;
  if (use("--batch-size")) c.trainer.batch_size = a.batch_size;
  if (use("--log-every")) c.trainer.log_every = a.log_every;
  if (use("--checkpoint-every")) c.trainer.checkpoint_every = a.checkpoint_every;
  if (use("--val-fraction")) c.val_fraction = a.val_fraction;
  if (use("--seed")) c.seed = a.seed;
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
  if (file && !a.given("--alg") && !file->algorithm.empty()) alg = file->algorithm;
  alg = algorithms::with_ccil_dynamics(alg, a.ccil_dynamics);
  const auto task = task_name.empty() ? nullptr : tasks::make_task(task_name);
  auto config = resolve(a, task.get(), alg, file.get());
  if (!a.autoencoder.empty()) {
    if (!task || !task->info().trains_encoder) throw UsageError("--autoencoder is for --task visual");
    config.encoder_path = a.autoencoder;
  }
  const auto* algorithm = task ? &task->algorithm(alg) : nullptr;
  datasets::Dataset data;
  if (algorithm && algorithm->data == algorithms::DataSource::kOwnRounds) {
    // e.g. DART: its own noise-injected rounds of expert data, kept beside the policy.
    if (!a.data.empty()) throw UsageError("--alg " + alg + " collects its own data: drop --data, give --demos N");
    if (a.demos <= 0) throw UsageError("--alg " + alg + " collects its own data: give --demos N");
    const auto* rounds = task->round_collection();
    if (!rounds) throw UsageError("task " + task->name() + " cannot collect the rounds that --alg " + alg + " needs");
    // The learners train as long as the policy when --epochs or the file says so.
    const int64_t learner_epochs = a.given("--epochs") || file ? config.trainer.epochs : 0;
    data = rounds->collect_rounds(rounds->rounds_for(a.demos), config.seed, a.out + "/" + alg, learner_epochs,
                                  &std::cout);
    datasets::save_csv(data, a.out + "/" + alg + "_data.csv");
    std::cout << fmt::format("{} data: {} rows, {} episodes -> {}/{}_data.csv\n", alg, data.size(),
                             data.num_episodes(), a.out, alg);
  } else {
    if (a.demos > 0) throw UsageError("--demos is only for algorithms that collect their own data (dart)");
    if (a.data.empty()) throw UsageError("--data is required (a dataset CSV)");
    data = datasets::load_csv(a.data, task ? task->csv_options() : datasets::CsvLoadOptions{});
    if (task) task->validate_data(data, a.data);
    std::cout << fmt::format("loaded {}: {} rows, {} episodes, nx={} ny={} nu={}\n", a.data, data.size(),
                             data.num_episodes(), data.nx(), data.ny(), data.nu());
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
}

}  // namespace

void add_train_command(CLI::App& app) {
  auto a = std::make_shared<TrainArgs>();
  auto* cmd = app.add_subcommand("train", "Train a BC or Stable-BC policy on a dataset");
  auto& f = a->flags;
  cmd->add_option("--data", a->data, "Dataset CSV (episode,t,x0..,y0..,u0..)");
  cmd->add_option("--autoencoder", a->autoencoder,
                  "Visual: a trained autoencoder.pt to reuse (default: train one into OUT)");
  cmd->add_option("--seconds", a->seconds, "Air hockey: train on this many seconds of the data's rows (20 Hz)")
      ->check(positive());
  cmd->add_option("--subject-draw", a->subject_draw,
                  "With --seconds: rows drawn with_replacement (the reference) or without_replacement")
      ->check(CLI::IsMember({"with_replacement", "without_replacement"}))->capture_default_str();
  cmd->add_option("--demos", a->demos, "Demonstrations, for algorithms that collect their own data (dart)")
      ->check(positive());
  cmd->add_option("--task", a->task, "Apply a paper task's policy and training settings")
      ->check(CLI::IsMember(tasks::task_list()));
  std::string alg_help = "Algorithm (bc and stable_bc need no --task; the others a task that offers them):";
  for (const auto& alg : algorithms::all_algorithms()) alg_help += "\n  " + alg.name + ": " + alg.description;
  f["--alg"] = cmd->add_option("--alg", a->alg, alg_help)
                   ->capture_default_str();
  cmd->add_option("--config", a->config,
                  "Settings as JSON (a run's config.json); flags given here override them");
  cmd->add_option("--ccil-dynamics", a->ccil_dynamics,
                  "With --alg ccil or ccil_stable_bc: known dynamics (the reference) or a learned model")
      ->check(CLI::IsMember({"known", "learned"}))->capture_default_str();
  f["--model-based"] = cmd->add_flag("--model-based", a->model_based,
                                     "Stable-BC in its model-based form (paper Eq. 7); with no y "
                                     "columns both forms coincide");
  f["--dynamics"] = cmd->add_option("--dynamics", a->dynamics, "Robot dynamics x_dot = f(x, u)")
                        ->check(CLI::IsMember(dynamics::dynamics_list()))
                        ->capture_default_str();
  f["--lambda1"] = cmd->add_option("--lambda1", a->lambda1, "Weight of ||A2||_F (model-free)")
                       ->check(non_negative())->capture_default_str();
  f["--lambda2"] = cmd->add_option("--lambda2,--lambda", a->lambda2, "Weight of the eigenvalue term")
                       ->check(non_negative())->capture_default_str();
  f["--reduction"] = cmd->add_option("--reduction", a->reduction, "Batch reduction of the eigenvalue term")
                         ->check(CLI::IsMember({"sum", "mean"}))->capture_default_str();
  f["--stability"] = cmd->add_option("--stability", a->stability,
                                     "Stability criterion: continuous (Re eig(A) < 0, the paper's) or discrete "
                                     "(|eig(I + dt A)| < 1 - margin)")
                         ->check(CLI::IsMember({"continuous", "discrete"}))->capture_default_str();
  f["--stability-dt"] = cmd->add_option("--stability-dt", a->stability_dt,
                                        "Discrete criterion: the control step dt (default: the task's)")
                            ->check(positive())->capture_default_str();
  f["--margin"] = cmd->add_option("--margin", a->margin, "Discrete criterion: the radius is 1 - margin")
                      ->check(CLI::Range(0.0, 0.999999))->capture_default_str();
  f["--epochs"] = cmd->add_option("--epochs", a->epochs, "Training epochs")
                      ->check(positive())->capture_default_str();
  f["--lr"] = cmd->add_option("--lr", a->lr, "Adam learning rate")->check(positive())->capture_default_str();
  f["--weight-decay"] = cmd->add_option("--weight-decay", a->weight_decay, "Adam weight decay")
                            ->check(non_negative())->capture_default_str();
  f["--batch-size"] = cmd->add_option("--batch-size", a->batch_size, "Rows per step (0: training rows / 10)")
                          ->check(non_negative())->capture_default_str();
  f["--hidden"] = cmd->add_option("--hidden", a->hidden, "Hidden layer widths")->capture_default_str();
  f["--activation"] = cmd->add_option("--activation", a->activation, "Hidden activation")
                          ->check(CLI::IsMember({"relu", "tanh"}))->capture_default_str();
  f["--normalize"] = cmd->add_option("--normalize", a->normalization,
                                     "Input normalisation: per-column mean/std of the data, or none")
                         ->check(CLI::IsMember({"data", "none"}))->capture_default_str();
  f["--val-fraction"] = cmd->add_option("--val-fraction", a->val_fraction,
                                        "Fraction of episodes held out for validation")
                            ->check(CLI::Range(0.0, 0.95))->capture_default_str();
  f["--log-every"] = cmd->add_option("--log-every", a->log_every, "Epochs between progress lines (0: quiet)")
                         ->check(non_negative())->capture_default_str();
  f["--checkpoint-every"] = cmd->add_option("--checkpoint-every", a->checkpoint_every, "Epochs between checkpoints")
                                ->check(non_negative())->capture_default_str();
  f["--seed"] = cmd->add_option("--seed", a->seed, "Seed for weights, split and shuffling")
                    ->check(seed_value())->capture_default_str();
  cmd->add_flag("--resume", a->resume, "Continue from OUT/checkpoint.pt if it exists");
  cmd->add_option("--out", a->out, "Output folder")->capture_default_str();
  cmd->callback([a] { run_train(*a); });
}

}  // namespace stablebc::cli
