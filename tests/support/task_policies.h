#pragma once
// A task's policy shape (hidden layers, activation, the visual task's
// encoder in front) with random weights, normalisation and output map,
// exported as a policy.pt: what the deployment tests (runtime, ONNX, the
// evaluation backends) compare against TorchScript.
#include <torch/types.h>

#include <string>

#include "tests/support/test_support.h"

namespace stablebc::testing {

/// Writes DIR/<task>.pt and returns its path.
std::string export_task_policy(const std::string& task, const TempDir& dir, at::Generator& gen);

/// `rows` states for an exported policy of `task`: normal, std 3, around the
/// normalisation's range; the visual task's pixels uniform in 0..255.
torch::Tensor random_states(const std::string& task, int64_t rows, int64_t nx, int64_t ny, at::Generator& gen);

}  // namespace stablebc::testing
