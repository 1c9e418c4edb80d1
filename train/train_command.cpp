// `stablebc train`: train a policy on a dataset file and write a deployable
// TorchScript policy, a checkpoint, the resolved config and the loss curve.
// With --task, the task's policy and training settings apply and any flag
// given on the command line overrides them.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <iostream>
#include <map>
#include <memory>

#include "stablebc/datasets/csv_format.h"
#include "src/cli/cli_support.h"
#include "src/cli/commands.h"
#include "stablebc/common/error.h"
#include "stablebc/tasks/task.h"
#include "stablebc/training/train_run.h"

namespace stablebc::cli {
namespace {

struct TrainArgs {
  std::string task, data, out = "results/train", autoencoder;
  std::string alg = "bc", dynamics = "single_integrator", ccil_dynamics = "known";
  std::string hidden = "64,64", activation = "relu", normalization = "data", reduction = "sum";
  bool model_based = false, resume = false;
  double lambda1 = 0.1, lambda2 = 10.0, lr = 1e-4, weight_decay = 0.0, val_fraction = 0.0;
  int64_t epochs = 4000, batch_size = 0, log_every = 100, checkpoint_every = 0, demos = 0, seconds = 0;
  uint64_t seed = 0;
  std::map<std::string, CLI::Option*> flags;  // to tell given flags from defaults
  bool given(const std::string& name) const { return flags.at(name)->count() > 0; }
};

training::TrainRunConfig resolve(const TrainArgs& a, const tasks::Task* task) {
  training::TrainRunConfig c;
  if (task) {
    task->check_algorithm(a.alg);
    c = task->train_config(a.alg);
  } else {
    if (a.alg != "bc" && a.alg != "stable_bc")
      throw UsageError("--alg " + a.alg + " needs a --task (without one: bc or stable_bc)");
    c.algorithm = a.alg;
  }
  // Without a task every default applies; with one, only what the user gave.
  auto use = [&](const char* name) { return !task || a.given(name); };
  if (use("--dynamics")) c.dynamics = a.dynamics;
  if (use("--model-based")) c.model_based = a.model_based;
  if (use("--hidden")) c.hidden = parse_int_list(a.hidden, "--hidden");
  if (use("--activation")) c.activation = models::parse_activation(a.activation);
  if (use("--normalize")) c.normalization = training::parse_normalization(a.normalization);
  if (use("--reduction")) c.trainer.loss.eigen.reduction = loss::parse_reduction(a.reduction);
  if (use("--lambda1")) c.trainer.loss.lambda_a2 = a.lambda1;
  if (use("--lambda2")) c.trainer.loss.lambda_eig = a.lambda2;
  if (use("--lr")) c.trainer.lr = a.lr;
  if (use("--weight-decay")) c.trainer.weight_decay = a.weight_decay;
  if (use("--epochs")) c.trainer.epochs = a.epochs;
  if (use("--batch-size")) c.trainer.batch_size = a.batch_size;
  if (use("--log-every")) c.trainer.log_every = a.log_every;
  if (use("--checkpoint-every")) c.trainer.checkpoint_every = a.checkpoint_every;
  if (use("--val-fraction")) c.val_fraction = a.val_fraction;
  c.seed = a.seed;
  c.resume = a.resume;
  c.out_dir = a.out;
  return c;
}

void run_train(TrainArgs a) {
  a.alg = tasks::resolve_ccil_variant(a.alg, a.ccil_dynamics);
  const auto task = a.task.empty() ? nullptr : tasks::make_task(a.task);
  auto config = resolve(a, task.get());
  if (!a.autoencoder.empty()) {
    if (!task || task->name() != "visual") throw UsageError("--autoencoder is for --task visual");
    config.encoder_path = a.autoencoder;
  }
  datasets::Dataset data;
  if (task && task->collects_own_data(a.alg)) {
    // e.g. DART: its own noise-injected rounds of expert data, kept beside the policy.
    if (!a.data.empty()) throw UsageError("--alg " + a.alg + " collects its own data: drop --data, give --demos N");
    if (a.demos <= 0) throw UsageError("--alg " + a.alg + " collects its own data: give --demos N");
    data = task->collect_own(a.alg, task->collection_rounds(a.alg, a.demos), a.seed, a.out + "/" + a.alg,
                             a.given("--epochs") ? a.epochs : 0, &std::cout);
    datasets::save_csv(data, a.out + "/" + a.alg + "_data.csv");
    std::cout << fmt::format("{} data: {} rows, {} episodes -> {}/{}_data.csv\n", a.alg, data.size(),
                             data.num_episodes(), a.out, a.alg);
  } else {
    if (a.demos > 0) throw UsageError("--demos is only for algorithms that collect their own data (dart)");
    if (a.data.empty()) throw UsageError("--data is required (a dataset CSV)");
    data = datasets::load_csv(a.data, task ? task->csv_options() : datasets::CsvLoadOptions{});
    if (task) task->validate_data(data, a.data);
    std::cout << fmt::format("loaded {}: {} rows, {} episodes, nx={} ny={} nu={}\n", a.data, data.size(),
                             data.num_episodes(), data.nx(), data.ny(), data.nu());
    if (a.seconds > 0) {  // e.g. air hockey: 15 s of a player's rows, drawn as the reference does
      if (!task) throw UsageError("--seconds needs --task (air_hockey)");
      data = task->take_amount(data, a.seconds, a.seed ^ 0x5ec0, a.data);
      std::cout << fmt::format("drew {} s of data: {} rows\n", a.seconds, data.size());
    }
  }
  if (task) {
    data = task->training_data(a.alg, data, a.seed ^ 0xa5a5);
    std::cout << fmt::format("task {}, algorithm {}: {} training rows\n", task->name(), a.alg, data.size());
  }
  if (task) task->prepare(config, data, a.out, &std::cout);  // e.g. the visual task's autoencoder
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
  cmd->add_option("--demos", a->demos, "Demonstrations, for algorithms that collect their own data (dart)")
      ->check(positive());
  cmd->add_option("--task", a->task, "Apply a paper task's policy and training settings")
      ->check(CLI::IsMember(tasks::task_list()));
  cmd->add_option("--alg", a->alg, "Algorithm: bc, stable_bc; with --task also the task's (e.g. ccil)")
      ->capture_default_str();
  cmd->add_option("--ccil-dynamics", a->ccil_dynamics,
                  "With --alg ccil or ccil_stable_bc: known dynamics (the reference) or a learned model")
      ->check(CLI::IsMember({"known", "learned"}))->capture_default_str();
  f["--model-based"] = cmd->add_flag("--model-based", a->model_based,
                                     "Stable-BC in its model-based form (paper Eq. 7); with no y "
                                     "columns both forms coincide");
  f["--dynamics"] = cmd->add_option("--dynamics", a->dynamics, "Robot dynamics x_dot = f(x, u)")
                        ->check(CLI::IsMember({"single_integrator", "quadrotor"}))
                        ->capture_default_str();
  f["--lambda1"] = cmd->add_option("--lambda1", a->lambda1, "Weight of ||A2||_F (model-free)")
                       ->check(non_negative())->capture_default_str();
  f["--lambda2"] = cmd->add_option("--lambda2,--lambda", a->lambda2, "Weight of the eigenvalue term")
                       ->check(non_negative())->capture_default_str();
  f["--reduction"] = cmd->add_option("--reduction", a->reduction, "Batch reduction of the eigenvalue term")
                         ->check(CLI::IsMember({"sum", "mean"}))->capture_default_str();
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
  cmd->add_option("--seed", a->seed, "Seed for weights, split and shuffling")->check(seed_value())->capture_default_str();
  cmd->add_flag("--resume", a->resume, "Continue from OUT/checkpoint.pt if it exists");
  cmd->add_option("--out", a->out, "Output folder")->capture_default_str();
  cmd->callback([a] { run_train(*a); });
}

}  // namespace stablebc::cli
