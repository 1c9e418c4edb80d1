// The visual task's autoencoder (441-512-256-128-10 and back): one training
// epoch at 500 images (10 steps at batch 50, as train_autoencoder runs it),
// with the trainer's FusedAdam and, for the ratio in the same run, with
// torch::optim::Adam, the optimiser the project used before (the same
// numbers: FusedAdam is bit for bit torch::optim::Adam's on this machine).
// A full training is 4000 of these epochs.
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include "stablebc/models/autoencoder.h"
#include "stablebc/models/initialization.h"
#include "stablebc/training/autoencoder_training.h"
#include "stablebc/training/fused_adam.h"

namespace {

template <typename Optimizer>
void autoencoder_epoch(benchmark::State& state) {
  torch::set_num_threads(1);
  const int64_t n = state.range(0);
  stablebc::models::Autoencoder model(stablebc::models::AutoencoderOptions(441));
  model->reset_parameters(1);
  // images like the task's: dark, one bright goal pixel each, drawn from a seeded generator
  auto pixels = torch::zeros({n, 441});
  const auto goal = torch::randint(0, 441, {n}, stablebc::models::make_generator(5), torch::kLong);
  pixels.scatter_(1, goal.unsqueeze(1), 255.0);
  Optimizer optimizer(model->parameters(), torch::optim::AdamOptions(1e-3));
  int64_t epoch = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(stablebc::training::autoencoder_epoch(model, optimizer, pixels, n / 10, 3, ++epoch));
}

}  // namespace

BENCHMARK_TEMPLATE(autoencoder_epoch, stablebc::training::FusedAdam)
    ->Name("autoencoder_epoch/fused_adam")->Arg(500)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(autoencoder_epoch, torch::optim::Adam)
    ->Name("autoencoder_epoch/torch_adam")->Arg(500)->Unit(benchmark::kMillisecond);
