#pragma once
/// \file
/// The behavior-cloned policy u = pi(x, y): an MLP over the state s = (x, y) with
/// input normalisation and an output affine map built in:
///   pi(s) = MLP((s - input_mean) / input_std) * output_scale + output_offset.
#include <torch/nn/module.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>

#include "stablebc/models/initialization.h"

#include <string>
#include <vector>

namespace stablebc::models {

enum class Activation { kReLU, kTanh };
Activation parse_activation(const std::string& name);  ///< "relu" | "tanh"; InputError otherwise
std::string to_string(Activation activation);

struct PolicyOptions {
  PolicyOptions(int64_t nx, int64_t ny, int64_t nu) : nx_(nx), ny_(ny), nu_(nu) {}
  TORCH_ARG(int64_t, nx);                              ///< robot state dimension
  TORCH_ARG(int64_t, ny);                              ///< environment state dimension (may be 0)
  TORCH_ARG(int64_t, nu);                              ///< action dimension
  TORCH_ARG(std::vector<int64_t>, hidden) = {64, 64};  ///< hidden layer widths
  TORCH_ARG(Activation, activation) = Activation::kReLU;
};

class PolicyImpl : public torch::nn::Module {
 public:
  explicit PolicyImpl(PolicyOptions options);

  /// state [B, nx + ny] -> action [B, nu], unclipped.
  torch::Tensor forward(const torch::Tensor& state);

  /// Xavier-uniform weights and zero biases, drawn from `generator`.
  void reset_parameters(at::Generator generator);

  /// mean, std: [nx + ny]; std must be positive.
  void set_input_normalization(const torch::Tensor& mean, const torch::Tensor& std);
  /// scale, offset: [nu].
  void set_output_affine(const torch::Tensor& scale, const torch::Tensor& offset);
  /// Re-derives which of the two maps are the identity; call after loading buffers.
  void refresh_flags();

  const PolicyOptions& options() const { return options_; }
  const std::vector<torch::nn::Linear>& layers() const { return layers_; }
  const torch::Tensor& input_mean() const { return input_mean_; }
  const torch::Tensor& input_std() const { return input_std_; }
  const torch::Tensor& output_scale() const { return output_scale_; }
  const torch::Tensor& output_offset() const { return output_offset_; }

 private:
  PolicyOptions options_;
  std::vector<torch::nn::Linear> layers_;
  torch::Tensor input_mean_, input_std_, output_scale_, output_offset_;
  /// Normalisation and output map are skipped in forward while they are the identity.
  bool normalize_ = false, affine_output_ = false;
};
TORCH_MODULE(Policy);


}  // namespace stablebc::models
