#include "stablebc/models/torchscript_export.h"

#include <fmt/format.h>
#include <torch/script.h>
#include <torch/torch.h>

#include <filesystem>
#include <sstream>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/common/zip_archive.h"
#include "stablebc/models/finite_weights.h"

namespace stablebc::models {
namespace {

// The forward's source: TorchScript inside define() cannot resolve
// torch.nn.functional, so layers are written with torch.matmul.
std::string forward_source(size_t n_layers, Activation activation, size_t n_encoder_layers) {
  const char* act = activation == Activation::kReLU ? "torch.relu" : "torch.tanh";
  std::string src =
      "def forward(self, state: Tensor) -> Tensor:\n"
      "    assert state.dim() == 2 and state.size(1) == self.nx + self.ny, "
      "'policy expects state [B, nx + ny]'\n"
      "    s = state.to(self.input_mean.dtype)\n";
  if (n_encoder_layers > 0) {  // s = (x, pixels) -> (x, E(pixels))
    src += "    e = s.narrow(1, self.nx, self.ny) / self.pixel_scale\n";
    for (size_t i = 0; i < n_encoder_layers; ++i) {
      const std::string affine = fmt::format("torch.matmul(e, self.ew{}.t()) + self.eb{}", i, i);
      src += i + 1 < n_encoder_layers ? fmt::format("    e = torch.relu({})\n", affine)
                                      : fmt::format("    e = {}\n", affine);
    }
    src += "    s = torch.cat([s.narrow(1, 0, self.nx), e], 1)\n";
  }
  src += "    h = (s - self.input_mean) / self.input_std\n";
  for (size_t i = 0; i < n_layers; ++i) {
    const std::string affine = fmt::format("torch.matmul(h, self.w{}.t()) + self.b{}", i, i);
    if (i + 1 < n_layers)
      src += fmt::format("    h = {}({})\n", act, affine);
    else
      src += fmt::format("    h = {}\n", affine);
  }
  src += "    return h * self.output_scale + self.output_offset\n";
  return src;
}

}  // namespace

void export_policy(Policy& policy, const ExportInfo& info, const std::string& path) {
  torch::NoGradGuard no_grad;
  expect_finite_weights(named_weights(*policy), path, "(cannot export a policy that diverged)");
  if (info.encoder) expect_finite_weights(named_weights(*info.encoder), path, "(in the encoder)");
  torch::jit::Module m("StableBcPolicy");
  const auto& opt = policy->options();
  const auto f32 = torch::kFloat32;
  m.register_attribute("nx", c10::IntType::get(), opt.nx());
  const int64_t ny = info.encoder ? info.encoder->options().input() : opt.ny();
  if (info.encoder && info.encoder->options().latent() != opt.ny())
    throw InputError(fmt::format("export: the encoder's code has {} values, the policy expects {}",
                                 info.encoder->options().latent(), opt.ny()));
  m.register_attribute("ny", c10::IntType::get(), ny);
  m.register_attribute("nu", c10::IntType::get(), opt.nu());
  m.register_attribute("algorithm", c10::StringType::get(), info.algorithm);
  m.register_attribute("dynamics", c10::StringType::get(), info.dynamics);
  m.register_attribute("task", c10::StringType::get(), info.task);
  m.register_buffer("input_mean", policy->input_mean().detach().to(f32).clone());
  m.register_buffer("input_std", policy->input_std().detach().to(f32).clone());
  m.register_buffer("output_scale", policy->output_scale().detach().to(f32).clone());
  m.register_buffer("output_offset", policy->output_offset().detach().to(f32).clone());
  const auto& layers = policy->layers();
  for (size_t i = 0; i < layers.size(); ++i) {
    m.register_parameter("w" + std::to_string(i), layers[i]->weight.detach().to(f32).clone(), false);
    m.register_parameter("b" + std::to_string(i), layers[i]->bias.detach().to(f32).clone(), false);
  }
  size_t n_encoder = 0;
  if (info.encoder) {
    const auto& enc = info.encoder->encoder_layers();
    n_encoder = enc.size();
    m.register_buffer("pixel_scale", torch::tensor(info.encoder->options().pixel_scale(), f32));
    for (size_t i = 0; i < enc.size(); ++i) {
      m.register_parameter("ew" + std::to_string(i), enc[i]->weight.detach().to(f32).clone(), false);
      m.register_parameter("eb" + std::to_string(i), enc[i]->bias.detach().to(f32).clone(), false);
    }
  }
  m.define(forward_source(layers.size(), opt.activation(), n_encoder));
  // In memory first: LibTorch's file writer finishes the archive in its
  // destructor, where a full disk would end the program.
  std::ostringstream bytes;
  m.save(bytes);
  write_bytes_atomically(path, bytes.str());
}

ExportedPolicy::ExportedPolicy(const std::string& path) : path_(path) {
  if (!std::filesystem::exists(path))
    throw InputError(path + ": policy file not found");
  const std::string bytes = read_verified_archive(path);
  try {
    std::istringstream in(bytes);
    module_ = std::make_unique<torch::jit::Module>(torch::jit::load(in));
  } catch (const std::exception&) {
    throw InputError(path + ": not a TorchScript policy (torch::jit::load failed; a checkpoint.pt "
                            "is not a policy: use policy.pt)");
  }
  try {
    info_.nx = module_->attr("nx").toInt();
    info_.ny = module_->attr("ny").toInt();
    info_.nu = module_->attr("nu").toInt();
    info_.algorithm = module_->attr("algorithm").toStringRef();
    info_.dynamics = module_->attr("dynamics").toStringRef();
    info_.task = module_->attr("task").toStringRef();
  } catch (const std::exception&) {  // c10::Error, or jit's ObjectAttributeError
    throw InputError(path + ": TorchScript module lacks the policy attributes "
                            "(nx, ny, nu, algorithm, dynamics, task); was it exported by stablebc?");
  }
  NamedTensors weights;
  for (const auto& p : module_->named_parameters()) weights.emplace_back(p.name, p.value);
  for (const auto& b : module_->named_buffers()) weights.emplace_back(b.name, b.value);
  expect_finite_weights(weights, path);
  module_->eval();
}

ExportedPolicy::~ExportedPolicy() = default;
ExportedPolicy::ExportedPolicy(ExportedPolicy&&) noexcept = default;
ExportedPolicy& ExportedPolicy::operator=(ExportedPolicy&&) noexcept = default;

torch::Tensor ExportedPolicy::forward(const torch::Tensor& state) {
  if (state.dim() != 2 || state.size(1) != info_.nx + info_.ny)
    throw InputError(fmt::format("{}: policy expects states with {} columns (nx {} + ny {}), got {}",
                                 path_, info_.nx + info_.ny, info_.nx, info_.ny,
                                 state.dim() == 2 ? state.size(1) : -1));
  const auto input = state.to(torch::kFloat32);
  if (!torch::isfinite(input).all().item<bool>()) {
    const auto bad = (~torch::isfinite(input)).nonzero()[0];
    throw InputError(fmt::format(
        "{}: state row {} column {} is {} as float32 (the policy's precision: |values| must be "
        "below 3.4e38)",
        path_, bad[0].item<int64_t>() + 1, bad[1].item<int64_t>() + 1,
        state[bad[0].item<int64_t>()][bad[1].item<int64_t>()].item<double>()));
  }
  auto action = backend_ ? backend_->forward(input.contiguous()) : module_->forward({input}).toTensor();
  if (!torch::isfinite(action).all().item<bool>())
    throw InputError(path_ + ": the policy's output is NaN or infinite");
  return action;
}

void ExportedPolicy::set_backend(std::unique_ptr<PolicyBackend> backend) { backend_ = std::move(backend); }

std::string ExportedPolicy::backend_name() const { return backend_ ? backend_->name() : "torchscript"; }

std::map<std::string, torch::Tensor> ExportedPolicy::tensors() const {
  std::map<std::string, torch::Tensor> t;
  for (const auto& p : module_->named_parameters()) t[p.name] = p.value;
  for (const auto& b : module_->named_buffers()) t[b.name] = b.value;
  return t;
}

std::string ExportedPolicy::forward_graph() const { return module_->get_method("forward").graph()->toString(); }

void ExportedPolicy::expect_dimensions(int64_t nx, int64_t ny, int64_t nu) const {
  if (info_.nx != nx || info_.ny != ny || info_.nu != nu)
    throw InputError(fmt::format(
        "{}: policy has nx={}, ny={}, nu={} (task '{}'), expected nx={}, ny={}, nu={}", path_,
        info_.nx, info_.ny, info_.nu, info_.task, nx, ny, nu));
}

}  // namespace stablebc::models
