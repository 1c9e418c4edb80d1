// `stablebc train`: train a BC or Stable-BC policy on a dataset file and write
// a deployable TorchScript policy, a checkpoint, the resolved config and the
// loss curve.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "datasets/csv_format.h"
#include "src/cli/cli_support.h"
#include "src/cli/commands.h"
#include "src/common/error.h"
#include "src/training/train_run.h"

namespace stablebc::cli {
namespace {

struct TrainArgs {
  std::string data;
  std::string hidden = "64,64";
  std::string activation = "relu";
  std::string normalization = "data";
  std::string reduction = "sum";
  training::TrainRunConfig run;
};

void run_train(const TrainArgs& a) {
  training::TrainRunConfig c = a.run;
  c.hidden = parse_int_list(a.hidden, "--hidden");
  c.activation = models::parse_activation(a.activation);
  c.normalization = training::parse_normalization(a.normalization);
  c.trainer.loss.eigen.reduction = loss::parse_reduction(a.reduction);
  const auto data = datasets::load_csv(a.data);
  std::cout << fmt::format("loaded {}: {} rows, {} episodes, nx={} ny={} nu={}\n", a.data,
                           data.size(), data.num_episodes(), data.nx(), data.ny(), data.nu());
  const auto result = training::run_training(c, data, &std::cout);
  const auto& last = result.history.back();
  std::cout << fmt::format("final loss {:.5g} (mse {:.5g}); wrote {} and {}/loss_curve.csv\n",
                           last.total, last.mse, result.policy_path, c.out_dir);
}

}  // namespace

void add_train_command(CLI::App& app) {
  auto args = std::make_shared<TrainArgs>();
  auto* cmd = app.add_subcommand("train", "Train a BC or Stable-BC policy on a dataset");
  auto& r = args->run;
  auto& t = r.trainer;
  cmd->add_option("--data", args->data, "Dataset CSV (episode,t,x0..,y0..,u0..)")->required();
  cmd->add_option("--alg", r.algorithm, "Algorithm")
      ->check(CLI::IsMember({"bc", "stable_bc"}))
      ->capture_default_str();
  cmd->add_flag("--model-based", r.model_based,
                "Stable-BC in its model-based form (paper Eq. 7): needs known dynamics of every "
                "state; with no y columns both forms coincide");
  cmd->add_option("--dynamics", r.dynamics, "Robot dynamics x_dot = f(x, u)")
      ->check(CLI::IsMember({"single_integrator", "quadrotor"}))
      ->capture_default_str();
  cmd->add_option("--lambda1", t.loss.lambda_a2, "Weight of ||A2||_F (model-free)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--lambda2,--lambda", t.loss.lambda_eig, "Weight of the eigenvalue term")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--reduction", args->reduction, "Batch reduction of the eigenvalue term")
      ->check(CLI::IsMember({"sum", "mean"}))
      ->capture_default_str();
  cmd->add_option("--epochs", t.epochs, "Training epochs")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--lr", t.lr, "Adam learning rate")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--weight-decay", t.weight_decay, "Adam weight decay")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--batch-size", t.batch_size, "Rows per step (0: training rows / 10)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--hidden", args->hidden, "Hidden layer widths")->capture_default_str();
  cmd->add_option("--activation", args->activation, "Hidden activation")
      ->check(CLI::IsMember({"relu", "tanh"}))
      ->capture_default_str();
  cmd->add_option("--normalize", args->normalization,
                  "Input normalisation: per-column mean/std of the data, or none")
      ->check(CLI::IsMember({"data", "none"}))
      ->capture_default_str();
  cmd->add_option("--val-fraction", r.val_fraction, "Fraction of episodes held out for validation")
      ->check(CLI::Range(0.0, 0.95))
      ->capture_default_str();
  cmd->add_option("--seed", r.seed, "Seed for weights, split and shuffling")->capture_default_str();
  cmd->add_option("--log-every", t.log_every, "Epochs between progress lines (0: quiet)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--checkpoint-every", t.checkpoint_every, "Epochs between checkpoints")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_flag("--resume", r.resume, "Continue from OUT/checkpoint.pt if it exists");
  cmd->add_option("--out", r.out_dir, "Output folder")->capture_default_str();
  cmd->callback([args] { run_train(*args); });
}

}  // namespace stablebc::cli
