#pragma once
/// \file
/// A NaN or infinite weight is an error where it appears (after a training
/// epoch, before an export, on loading a file), never an output.
#include <torch/types.h>

#include <string>
#include <utility>
#include <vector>

namespace torch::nn {
class Module;
}

namespace stablebc::models {

using NamedTensors = std::vector<std::pair<std::string, torch::Tensor>>;

/// Name of the first tensor in `named` holding a NaN or infinite value; empty if none.
std::string first_non_finite(const NamedTensors& named);

/// Throws InputError "<where>: weight '<name>' holds NaN or infinite values <why>"
/// for the first non-finite tensor of `named`.
void expect_finite_weights(const NamedTensors& named, const std::string& where,
                           const std::string& why = "");

/// The parameters and buffers of a module, by name.
NamedTensors named_weights(const torch::nn::Module& module);

}  // namespace stablebc::models
