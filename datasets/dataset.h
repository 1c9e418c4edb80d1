#pragma once
/// \file
/// The one dataset type shared by all four tasks: demonstrations as rows of
/// robot state x, environment state y (possibly empty) and expert action u.
#include <torch/types.h>

#include <cstdint>
#include <vector>

namespace stablebc::datasets {

struct Dataset {
  torch::Tensor x;                ///< [N, nx] robot state, float64
  torch::Tensor y;                ///< [N, ny] environment state, float64 (ny may be 0)
  torch::Tensor u;                ///< [N, nu] expert action, float64 (nu may be 0 for predict)
  std::vector<int64_t> episode;   ///< [N] demonstration id of each row
  std::vector<int64_t> t;         ///< [N] time step of each row within its episode

  int64_t size() const { return x.defined() ? x.size(0) : 0; }
  int64_t nx() const { return x.size(1); }
  int64_t ny() const { return y.size(1); }
  int64_t nu() const { return u.size(1); }

  /// [N, nx + ny]: the policy input, x then y.
  torch::Tensor state() const;

  /// The rows at `rows`, in that order.
  Dataset select(const std::vector<int64_t>& rows) const;

  /// Number of distinct episode ids.
  int64_t num_episodes() const;

  /// Throws InputError if the fields disagree in size or dtype.
  void validate() const;
};

/// Builds a dataset from tensors; episode ids default to one per row, t to 0.
Dataset make_dataset(torch::Tensor x, torch::Tensor y, torch::Tensor u,
                     std::vector<int64_t> episode = {}, std::vector<int64_t> t = {});

/// The rows of the first `count` distinct episodes, in order of first
/// appearance (a prefix of nested demonstrations). InputError if
/// the dataset has fewer episodes.
Dataset first_episodes(const Dataset& data, int64_t count);

/// Rows of `a` then rows of `b` (same dimensions).
Dataset concat(const Dataset& a, const Dataset& b);

}  // namespace stablebc::datasets
