#include "stablebc/training/autoencoder_training.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <chrono>
#include <ostream>

#include "stablebc/datasets/batching.h"
#include "stablebc/common/duration.h"
#include "stablebc/common/error.h"
#include "stablebc/common/seed.h"
#include "stablebc/training/fused_adam.h"

namespace stablebc::training {

models::Autoencoder train_autoencoder(const torch::Tensor& pixels_in, const AutoencoderTrainOptions& o,
                                      std::ostream* log) {
  if (pixels_in.dim() != 2 || pixels_in.size(0) == 0)
    throw InputError("autoencoder: no images to train on");
  models::Autoencoder model(models::AutoencoderOptions(pixels_in.size(1)));
  model->reset_parameters(derive_seed(o.seed, SeedPurpose::kWeights));
  const auto pixels = pixels_in.to(torch::kFloat32).contiguous();
  const int64_t n = pixels.size(0);
  const int64_t batch = o.batch_size > 0 ? o.batch_size : std::max<int64_t>(1, n / 10);
  FusedAdam optimizer(model->parameters(), torch::optim::AdamOptions(o.lr));
  const auto start = std::chrono::steady_clock::now();
  model->train();
  for (int64_t epoch = 1; epoch <= o.epochs; ++epoch) {
    const double mean = autoencoder_epoch(model, optimizer, pixels, batch, o.seed, epoch);
    if (!std::isfinite(mean))
      throw TrainingDiverged(fmt::format("[{}] loss became non-finite at epoch {}", o.label, epoch));
    if (log && o.log_every > 0 && (epoch == 1 || epoch % o.log_every == 0 || epoch == o.epochs)) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      *log << fmt::format("[{}] epoch {:>5}/{}  mse {:.4g}  {} eta {}\n", o.label, epoch, o.epochs, mean,
                          format_duration(s),
                          format_duration(s / static_cast<double>(epoch) * static_cast<double>(o.epochs - epoch)));
      log->flush();
    }
  }
  model->eval();
  return model;
}

double autoencoder_epoch(models::Autoencoder& model, torch::optim::Optimizer& optimizer, const torch::Tensor& pixels,
                         int64_t batch, uint64_t seed, int64_t epoch) {
  double sum = 0;
  const auto batches = datasets::make_batches(datasets::epoch_order(pixels.size(0), seed, epoch), batch);
  for (const auto& rows : batches) {
    auto idx = torch::from_blob(const_cast<int64_t*>(rows.data()), {static_cast<int64_t>(rows.size())},
                                torch::kLong);
    auto x = pixels.index_select(0, idx);
    // MSE on the network's scale (pixels / 255), as the reference trains it
    auto loss = torch::mse_loss(model->forward(x) / model->options().pixel_scale(), x / model->options().pixel_scale());
    model->zero_grad(/*set_to_none=*/true);
    loss.backward();
    optimizer.step();
    sum += loss.item<double>();
  }
  return sum / static_cast<double>(batches.size());
}

AutoencoderReport evaluate_autoencoder(models::Autoencoder& model, const torch::Tensor& pixels_in) {
  torch::NoGradGuard no_grad;
  AutoencoderReport r;
  const auto pixels = pixels_in.to(torch::kFloat32);
  r.images = pixels.size(0);
  if (r.images == 0) return r;
  const auto decoded = model->forward(pixels);
  r.mse = torch::mse_loss(decoded, pixels).item<double>();
  r.goal_pixel_hit = decoded.argmax(1).eq(pixels.argmax(1)).to(torch::kFloat64).mean().item<double>();
  return r;
}

}  // namespace stablebc::training
