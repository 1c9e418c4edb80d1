#pragma once
/// \file
/// Training of the image autoencoder (spec section 3: MSE on pixels, Adam
/// 1e-4, 4000 epochs, batch N / 10), with progress lines, and the two figures
/// that say whether it works: the reconstruction error and how often the
/// decoded image's brightest pixel is the input's brightest (the goal) pixel.
#include <iosfwd>
#include <string>

#include <torch/types.h>

#include "stablebc/models/autoencoder.h"

namespace torch::optim {
class Optimizer;
}

namespace stablebc::training {

struct AutoencoderTrainOptions {
  double lr = 1e-4;
  int64_t epochs = 4000;
  int64_t batch_size = 0;   ///< 0: rows / 10 (at least 1)
  uint64_t seed = 0;        ///< weights and shuffling
  int64_t log_every = 500;  ///< epochs between progress lines; 0: quiet
  std::string label = "autoencoder";
};

struct AutoencoderReport {
  double mse = 0;               ///< mean squared pixel error (0..255 scale)
  double goal_pixel_hit = 0;    ///< fraction whose decoded argmax is the input's argmax
  int64_t images = 0;
};

/// pixels [N, input] (0..255).
models::Autoencoder train_autoencoder(const torch::Tensor& pixels, const AutoencoderTrainOptions& options,
                                      std::ostream* log);
AutoencoderReport evaluate_autoencoder(models::Autoencoder& model, const torch::Tensor& pixels);

/// One epoch of train_autoencoder: every image once, in the order
/// epoch_order(rows, seed, epoch) gives, `batch` at a time, each batch one
/// optimiser step on the MSE at the network's scale. pixels [N, input]
/// float32 (0..255). Returns the mean of the batches' losses.
double autoencoder_epoch(models::Autoencoder& model, torch::optim::Optimizer& optimizer, const torch::Tensor& pixels,
                         int64_t batch, uint64_t seed, int64_t epoch);

}  // namespace stablebc::training
