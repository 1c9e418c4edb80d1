#pragma once
/// \file
/// An exported policy as an ONNX model, for ONNX Runtime and the robot stacks
/// built on it: the whole forward of policy.pt (the visual task's encoder,
/// input normalisation, the MLP, the output map) as standard operators,
///
///     input  "state"  float32 [batch, nx + ny]   (x then y; visual: the raw pixels)
///     output "action" float32 [batch, nu]        (unclipped, as policy.pt's)
///
/// with the batch dimension named and free, opset kOnnxOpset, and the policy's
/// task, algorithm, dynamics, nx, ny and nu in the model's metadata. Every model
/// passes onnx::checker and ONNX's strict shape inference before it is written.
/// Written with Debian's libonnx (its protobuf classes and checker).
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "stablebc/models/torchscript_export.h"
#include "stablebc/runtime/policy_runtime.h"

namespace stablebc::models {

/// The ONNX operator set the exports use (Gemm, Relu, Tanh, Slice, Concat,
/// Sub, Div, Mul, Add, all as in opset 13).
constexpr int kOnnxOpset = 13;

/// The serialized, checked ModelProto of weights `w` (dynamics: the policy's
/// dynamics, for the metadata). InputError if onnx::checker refuses it.
std::string onnx_model(const runtime::PolicyWeights& w, const std::string& dynamics);

/// Writes `policy` as ONNX to `path` atomically.
void export_onnx(const ExportedPolicy& policy, const std::string& path);

/// What an ONNX file exported by stablebc says about itself, read back with
/// libonnx and checked again: InputError naming the file otherwise.
struct OnnxModelInfo {
  int64_t opset = 0, ir_version = 0;
  std::string input, output;          ///< the graph's input and output names
  std::string batch_dimension;        ///< the input's first dimension's name ("" if fixed)
  int64_t state_size = 0, nu = 0;
  int64_t nodes = 0, initializers = 0;
  std::vector<std::pair<std::string, std::string>> metadata;
};
OnnxModelInfo read_onnx_info(const std::string& path);

}  // namespace stablebc::models
