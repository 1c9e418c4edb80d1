#pragma once
/// \file
/// The image autoencoder of the visual point-mass task (spec section 3): an
/// MLP encoder 441-512-256-128-10 and its mirror decoder, ReLU between layers,
/// pixels scaled by 1/255 on the way in and by 255 on the way out. Trained
/// first (src/training/autoencoder_training.h), then frozen: the policy sees
/// the 10-dimensional code z = E(y) of the goal image y.
#include <torch/nn/module.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>

#include <string>
#include <vector>

namespace stablebc::models {

struct AutoencoderOptions {
  explicit AutoencoderOptions(int64_t input = 441) : input_(input) {}
  TORCH_ARG(int64_t, input);                                 ///< pixels
  TORCH_ARG(std::vector<int64_t>, hidden) = {512, 256, 128};  ///< encoder widths; the decoder mirrors them
  TORCH_ARG(int64_t, latent) = 10;
  TORCH_ARG(double, pixel_scale) = 255.0;                     ///< pixels / scale into the net, * scale out
};

class AutoencoderImpl : public torch::nn::Module {
 public:
  explicit AutoencoderImpl(AutoencoderOptions options = AutoencoderOptions());

  /// pixels [B, input] (0..255) -> code [B, latent]
  torch::Tensor encode(const torch::Tensor& pixels);
  /// code [B, latent] -> pixels [B, input]
  torch::Tensor decode(const torch::Tensor& code);
  /// pixels -> reconstructed pixels
  torch::Tensor forward(const torch::Tensor& pixels) { return decode(encode(pixels)); }

  /// Xavier-uniform weights and zero biases from `seed`.
  void reset_parameters(uint64_t seed);

  const AutoencoderOptions& options() const { return options_; }
  const std::vector<torch::nn::Linear>& encoder_layers() const { return encoder_; }

 private:
  AutoencoderOptions options_;
  std::vector<torch::nn::Linear> encoder_, decoder_;
};
TORCH_MODULE(Autoencoder);

/// Saves weights and sizes atomically; load throws InputError naming the file
/// when it is missing, unreadable or not an autoencoder of stablebc.
void save_autoencoder(Autoencoder& model, const std::string& path);
Autoencoder load_autoencoder(const std::string& path);

}  // namespace stablebc::models
