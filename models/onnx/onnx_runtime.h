#pragma once
/// \file
/// ONNX Runtime computing an exported policy, to check the ONNX export in a
/// real ONNX runtime and to evaluate a policy exactly as an ONNX-based robot
/// stack would run it (`stablebc eval --runtime onnx`). ONNX Runtime here is
/// the npm package onnxruntime-node (scripts/setup.sh installs it into
/// scripts/onnx/): a child process `node scripts/onnx/policy_server.js MODEL`
/// reads batches of states on a socket and answers with the actions.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "stablebc/models/torchscript_export.h"

namespace stablebc::models {

/// The folder holding policy_server.js and node_modules/onnxruntime-node:
/// $STABLEBC_ONNX_DIR if set, else the source tree's scripts/onnx.
std::string onnx_runtime_dir();

/// One ONNX Runtime session (one thread, all graph optimisations) in a node
/// process. Throws InputError with the reason (node or onnxruntime-node not
/// installed, the model refused: ONNX Runtime's own message) if it cannot start.
class OnnxRuntimeSession {
 public:
  /// `state_size` and `nu`: the model's input and output widths, checked
  /// against what ONNX Runtime reports.
  OnnxRuntimeSession(const std::string& onnx_path, int64_t state_size, int64_t nu);
  ~OnnxRuntimeSession();
  OnnxRuntimeSession(const OnnxRuntimeSession&) = delete;
  OnnxRuntimeSession& operator=(const OnnxRuntimeSession&) = delete;

  /// states [rows, state_size] row-major -> actions [rows, nu].
  std::vector<float> run(const float* states, int64_t rows);
  /// onnxruntime-node's version, as the server reports it.
  const std::string& version() const { return version_; }

 private:
  [[noreturn]] void fail(const std::string& what);
  void read_hello();
  void shutdown() noexcept;  ///< closes the socket, waits for node (kills it after 5 s), removes the log
  void send_all(const void* p, size_t n);
  void receive_all(void* p, size_t n, int timeout_ms);

  std::string model_, log_, version_;
  int64_t state_size_, nu_;
  int fd_ = -1;
  int pid_ = -1;
};

/// A backend running `policy` in ONNX Runtime: the policy exported to a
/// temporary ONNX file (removed with the backend) and served by a session.
std::unique_ptr<PolicyBackend> onnx_backend(const ExportedPolicy& policy);

}  // namespace stablebc::models
