#include "stablebc/models/policy.h"

#include <torch/torch.h>

#include <cmath>

#include "stablebc/common/error.h"

namespace stablebc::models {

Activation parse_activation(const std::string& name) {
  if (name == "relu") return Activation::kReLU;
  if (name == "tanh") return Activation::kTanh;
  throw InputError("unknown activation '" + name + "' (expected relu or tanh)");
}

std::string to_string(Activation activation) {
  return activation == Activation::kReLU ? "relu" : "tanh";
}


PolicyImpl::PolicyImpl(PolicyOptions options) : options_(std::move(options)) {
  TORCH_CHECK(options_.nx() > 0, "Policy: nx must be positive, got ", options_.nx());
  TORCH_CHECK(options_.ny() >= 0, "Policy: ny must be >= 0, got ", options_.ny());
  TORCH_CHECK(options_.nu() > 0, "Policy: nu must be positive, got ", options_.nu());
  int64_t in = options_.nx() + options_.ny();
  std::vector<int64_t> widths = options_.hidden();
  widths.push_back(options_.nu());
  for (size_t i = 0; i < widths.size(); ++i) {
    TORCH_CHECK(widths[i] > 0, "Policy: layer widths must be positive, got ", widths[i]);
    layers_.push_back(register_module("fc" + std::to_string(i), torch::nn::Linear(in, widths[i])));
    in = widths[i];
  }
  const int64_t ns = options_.nx() + options_.ny();
  input_mean_ = register_buffer("input_mean", torch::zeros({ns}));
  input_std_ = register_buffer("input_std", torch::ones({ns}));
  output_scale_ = register_buffer("output_scale", torch::ones({options_.nu()}));
  output_offset_ = register_buffer("output_offset", torch::zeros({options_.nu()}));
  reset_parameters(make_generator(0));
}

torch::Tensor PolicyImpl::forward(const torch::Tensor& state) {
  TORCH_CHECK(state.dim() == 2 && state.size(1) == options_.nx() + options_.ny(),
              "Policy: expected state [B, ", options_.nx() + options_.ny(), "], got ",
              state.sizes());
  auto h = normalize_ ? (state - input_mean_) / input_std_ : state;
  const size_t last = layers_.size() - 1;
  for (size_t i = 0; i < layers_.size(); ++i) {
    h = layers_[i]->forward(h);
    if (i == last) break;
    h = options_.activation() == Activation::kReLU ? torch::relu(h) : torch::tanh(h);
  }
  return affine_output_ ? torch::addcmul(output_offset_, h, output_scale_) : h;
}

void PolicyImpl::reset_parameters(at::Generator generator) {
  for (auto& layer : layers_) xavier_uniform_init(layer, generator);
}

void PolicyImpl::set_input_normalization(const torch::Tensor& mean, const torch::Tensor& std) {
  const int64_t ns = options_.nx() + options_.ny();
  TORCH_CHECK(mean.numel() == ns && std.numel() == ns,
              "Policy: normalisation needs mean and std of size ", ns, ", got ", mean.sizes(),
              " and ", std.sizes());
  TORCH_CHECK((std > 0).all().item<bool>(), "Policy: input std must be positive");
  torch::NoGradGuard no_grad;
  input_mean_.copy_(mean.reshape({ns}));
  input_std_.copy_(std.reshape({ns}));
  refresh_flags();
}

void PolicyImpl::refresh_flags() {
  normalize_ = !(input_mean_.eq(0).all().item<bool>() && input_std_.eq(1).all().item<bool>());
  affine_output_ =
      !(output_scale_.eq(1).all().item<bool>() && output_offset_.eq(0).all().item<bool>());
}

void PolicyImpl::set_output_affine(const torch::Tensor& scale, const torch::Tensor& offset) {
  const int64_t nu = options_.nu();
  TORCH_CHECK(scale.numel() == nu && offset.numel() == nu,
              "Policy: output map needs scale and offset of size ", nu, ", got ", scale.sizes(),
              " and ", offset.sizes());
  torch::NoGradGuard no_grad;
  output_scale_.copy_(scale.reshape({nu}));
  output_offset_.copy_(offset.reshape({nu}));
  refresh_flags();
}

}  // namespace stablebc::models
