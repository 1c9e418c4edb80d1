#pragma once
/// \file
/// Deployment: the trained policy as a TorchScript module whose
///   forward(state: Tensor[B, nx+ny]) -> Tensor[B, nu]
/// has the input normalisation and output map built in (state = x then y, output
/// unclipped), with attributes nx, ny, nu, algorithm, dynamics and task. It loads
/// with torch::jit::load in C++ and torch.jit.load in Python.
#include <torch/types.h>

#include <map>
#include <memory>
#include <string>

#include "stablebc/models/autoencoder.h"
#include "stablebc/models/policy.h"

namespace torch::jit {
struct Module;
}

namespace stablebc::models {

struct ExportInfo {
  std::string algorithm;  ///< e.g. "bc", "stable_bc"
  std::string dynamics;   ///< e.g. "single_integrator"
  std::string task;       ///< e.g. "generic", "intersection"
  /// With an encoder (the visual task's frozen autoencoder), the exported
  /// forward takes (x, raw pixels) and feeds (x, E(pixels)) to the policy;
  /// the file's ny is then the pixel count.
  AutoencoderImpl* encoder = nullptr;
};

/// Writes the module to `path` atomically.
void export_policy(Policy& policy, const ExportInfo& info, const std::string& path);

/// What an exported file says about itself.
struct ExportedPolicyInfo {
  int64_t nx = 0, ny = 0, nu = 0;
  std::string algorithm, dynamics, task;
};

/// What computes an exported policy's forward instead of LibTorch's TorchScript
/// interpreter: the LibTorch-free runtime (models/runtime_export.h) or ONNX
/// Runtime (onnx/onnx_runtime.h), so that an evaluation can run the policy
/// exactly as it will be deployed.
class PolicyBackend {
 public:
  virtual ~PolicyBackend() = default;
  /// "runtime", "onnx", ...
  virtual std::string name() const = 0;
  /// state [B, nx + ny] float32, contiguous, finite -> action [B, nu] float32.
  virtual torch::Tensor forward(const torch::Tensor& state) = 0;
};

/// A loaded exported policy: the module and its attributes. Throws InputError
/// naming the file when it is missing, not TorchScript, or lacks the attributes.
class ExportedPolicy {
 public:
  explicit ExportedPolicy(const std::string& path);
  ~ExportedPolicy();
  ExportedPolicy(ExportedPolicy&&) noexcept;
  ExportedPolicy& operator=(ExportedPolicy&&) noexcept;

  const ExportedPolicyInfo& info() const { return info_; }
  const std::string& path() const { return path_; }
  /// state [B, nx + ny] (any float dtype) -> action [B, nu], float32; through
  /// the backend if one is set, else TorchScript.
  torch::Tensor forward(const torch::Tensor& state);
  /// Computes forward() with `backend` from now on (nullptr: TorchScript again).
  void set_backend(std::unique_ptr<PolicyBackend> backend);
  /// "torchscript" or the backend's name.
  std::string backend_name() const;
  /// Throws InputError if the policy does not have these dimensions.
  void expect_dimensions(int64_t nx, int64_t ny, int64_t nu) const;
  /// The module's parameters and buffers by name, as loaded (and found
  /// finite) from the verified archive: what the other backends are built from.
  std::map<std::string, torch::Tensor> tensors() const;
  /// The forward method's TorchScript graph as text (where the activation is).
  std::string forward_graph() const;

 private:
  std::string path_;
  std::unique_ptr<torch::jit::Module> module_;
  std::unique_ptr<PolicyBackend> backend_;
  ExportedPolicyInfo info_;
};

}  // namespace stablebc::models
