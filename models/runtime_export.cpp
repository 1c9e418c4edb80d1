#include "stablebc/models/runtime_export.h"

#include <fmt/format.h>
#include <torch/types.h>

#include <map>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"

namespace stablebc::models {
namespace {

std::vector<float> values(const torch::Tensor& t) {
  const auto c = t.detach().to(torch::kFloat32).contiguous();
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

}  // namespace

runtime::PolicyWeights runtime_weights(const ExportedPolicy& policy) {
  // As the policy loaded them (it checked its archive, its attributes and its weights): not the file again.
  const auto t = policy.tensors();
  auto need = [&](const std::string& name) -> const torch::Tensor& {
    const auto it = t.find(name);
    if (it == t.end()) throw InputError(fmt::format("{}: the policy has no tensor {}", policy.path(), name));
    return it->second;
  };
  auto layers = [&](const std::string& w, const std::string& b) {
    std::vector<runtime::PolicyWeights::Layer> out;
    for (size_t i = 0; t.count(w + std::to_string(i)); ++i) {
      const auto& weight = need(w + std::to_string(i));
      const auto& bias = need(b + std::to_string(i));
      if (weight.dim() != 2 || bias.dim() != 1 || bias.size(0) != weight.size(0))
        throw InputError(fmt::format("{}: layer {}{} has the wrong shape", policy.path(), w, i));
      runtime::PolicyWeights::Layer l;
      l.out = weight.size(0);
      l.in = weight.size(1);
      l.weight = values(weight);
      l.bias = values(bias);
      out.push_back(std::move(l));
    }
    return out;
  };
  const auto& info = policy.info();
  runtime::PolicyWeights w;
  w.nx = info.nx;
  w.ny = info.ny;
  w.nu = info.nu;
  w.task = info.task;
  w.algorithm = info.algorithm;
  // The activation is in the forward's code, not an attribute.
  const std::string graph = policy.forward_graph();
  w.activation = graph.find("aten::tanh") != std::string::npos ? runtime::Activation::kTanh : runtime::Activation::kReLU;
  w.encoder = layers("ew", "eb");
  if (!w.encoder.empty()) w.pixel_scale = need("pixel_scale").item<float>();
  w.layers = layers("w", "b");
  if (w.layers.empty()) throw InputError(policy.path() + ": the policy has no layers (w0, b0, ...)");
  w.input_mean = values(need("input_mean"));
  w.input_std = values(need("input_std"));
  w.output_scale = values(need("output_scale"));
  w.output_offset = values(need("output_offset"));
  return w;
}

namespace {

class RuntimeBackend final : public PolicyBackend {
 public:
  explicit RuntimeBackend(const runtime::PolicyWeights& w) : rt_(w) {}
  std::string name() const override { return "runtime"; }
  torch::Tensor forward(const torch::Tensor& state) override {
    auto action = torch::empty({state.size(0), rt_.nu()}, torch::kFloat32);
    const float* s = state.data_ptr<float>();
    float* a = action.data_ptr<float>();
    for (int64_t r = 0; r < state.size(0); ++r) rt_.act(s + r * rt_.state_size(), a + r * rt_.nu());
    return action;
  }

 private:
  runtime::PolicyRuntime<float> rt_;
};

}  // namespace

std::unique_ptr<PolicyBackend> runtime_backend(const ExportedPolicy& policy) {
  return std::make_unique<RuntimeBackend>(runtime_weights(policy));
}

void export_runtime(const ExportedPolicy& policy, const std::string& path) {
  const auto w = runtime_weights(policy);
  write_atomically(path, [&](const std::string& tmp) {
    try {
      runtime::save_weights(w, tmp);
    } catch (const runtime::LoadError& e) {
      throw InputError(e.what());
    }
  });
}

}  // namespace stablebc::models
