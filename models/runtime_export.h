#pragma once
/// \file
/// The weights file of the LibTorch-free runtime (runtime/policy_runtime.h)
/// from an exported policy.pt: the same layers, normalisation, output map and
/// (visual task) encoder, as float32, with the policy's task and algorithm.
#include <memory>
#include <string>

#include "stablebc/models/torchscript_export.h"
#include "stablebc/runtime/policy_runtime.h"

namespace stablebc::models {

/// The weights of `policy`; InputError naming its file if it is not one of
/// the toolkit's exported policies (a tensor missing or of the wrong shape).
runtime::PolicyWeights runtime_weights(const ExportedPolicy& policy);

/// Writes runtime_weights(policy) to `path` atomically.
void export_runtime(const ExportedPolicy& policy, const std::string& path);

/// A backend that computes `policy`'s forward with runtime::PolicyRuntime<float>,
/// one row at a time, as a control loop would (set it with policy.set_backend).
std::unique_ptr<PolicyBackend> runtime_backend(const ExportedPolicy& policy);

}  // namespace stablebc::models
