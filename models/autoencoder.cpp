#include "stablebc/models/autoencoder.h"

#include <torch/torch.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "stablebc/models/policy.h"
#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/common/zip_archive.h"
#include "stablebc/models/finite_weights.h"
#include "stablebc/models/initialization.h"

namespace stablebc::models {
namespace {

torch::Tensor mlp(std::vector<torch::nn::Linear>& layers, torch::Tensor h) {
  for (size_t i = 0; i < layers.size(); ++i) {
    h = layers[i]->forward(h);
    if (i + 1 < layers.size()) h = torch::relu(h);
  }
  return h;
}

}  // namespace

AutoencoderImpl::AutoencoderImpl(AutoencoderOptions options) : options_(std::move(options)) {
  TORCH_CHECK(options_.input() > 0 && options_.latent() > 0 && options_.pixel_scale() > 0,
              "Autoencoder: input, latent and pixel_scale must be positive");
  std::vector<int64_t> widths = {options_.input()};
  for (auto w : options_.hidden()) widths.push_back(w);
  widths.push_back(options_.latent());
  for (size_t i = 0; i + 1 < widths.size(); ++i)
    encoder_.push_back(register_module("enc" + std::to_string(i), torch::nn::Linear(widths[i], widths[i + 1])));
  for (size_t i = widths.size() - 1; i > 0; --i)
    decoder_.push_back(register_module("dec" + std::to_string(widths.size() - 1 - i),
                                       torch::nn::Linear(widths[i], widths[i - 1])));
  reset_parameters(0);
}

torch::Tensor AutoencoderImpl::encode(const torch::Tensor& pixels) {
  TORCH_CHECK(pixels.dim() == 2 && pixels.size(1) == options_.input(), "Autoencoder: expected pixels [B, ",
              options_.input(), "], got ", pixels.sizes());
  return mlp(encoder_, pixels / options_.pixel_scale());
}

torch::Tensor AutoencoderImpl::decode(const torch::Tensor& code) {
  return mlp(decoder_, code) * options_.pixel_scale();
}

void AutoencoderImpl::reset_parameters(uint64_t seed) {
  auto gen = make_generator(seed);
  for (auto* layers : {&encoder_, &decoder_})
    for (auto& layer : *layers) xavier_uniform_init(layer, gen);
}

void save_autoencoder(Autoencoder& model, const std::string& path) {
  torch::serialize::OutputArchive archive;
  const auto& o = model->options();
  std::vector<int64_t> sizes = {o.input(), o.latent()};
  for (auto w : o.hidden()) sizes.push_back(w);
  archive.write("stablebc_autoencoder_sizes", torch::tensor(sizes, torch::kLong));
  archive.write("pixel_scale", torch::tensor(o.pixel_scale(), torch::kFloat64));
  model->save(archive);
  expect_finite_weights(named_weights(*model), path, "(the autoencoder diverged)");
  std::ostringstream bytes;  // in memory first, see models/torchscript_export.cpp
  archive.save_to(bytes);
  write_bytes_atomically(path, bytes.str());
}

Autoencoder load_autoencoder(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": autoencoder file not found");
  const std::string bytes = read_verified_archive(path);
  torch::serialize::InputArchive archive;
  try {
    std::istringstream stream(bytes);
    archive.load_from(stream);
    torch::Tensor sizes, scale;
    archive.read("stablebc_autoencoder_sizes", sizes);
    archive.read("pixel_scale", scale);
    const auto s = sizes.contiguous();
    const int64_t* p = s.data_ptr<int64_t>();
    AutoencoderOptions o(p[0]);
    o.latent(p[1]);
    o.hidden(std::vector<int64_t>(p + 2, p + s.numel()));
    o.pixel_scale(scale.item<double>());
    Autoencoder model(o);
    model->load(archive);
    expect_finite_weights(named_weights(*model), path);
    return model;
  } catch (const c10::Error&) {
    throw InputError(path + ": not an autoencoder saved by stablebc (unreadable or wrong contents)");
  }
}

}  // namespace stablebc::models
