#pragma once
/// \file
/// Seeded shuffling and batching, train/validation split by episode, and the
/// per-column statistics used to normalise policy inputs.
#include <torch/types.h>

#include <cstdint>
#include <utility>
#include <vector>

#include "stablebc/datasets/dataset.h"

namespace stablebc::datasets {

/// Holds out round(val_fraction * episodes) whole episodes (at least one when
/// val_fraction > 0) chosen by `seed`; rows of one episode never straddle the split.
struct Split {
  Dataset train;
  Dataset validation;  ///< size 0 when val_fraction == 0
};
Split split_by_episode(const Dataset& data, double val_fraction, uint64_t seed);

/// Row order for one epoch: a permutation of 0..n-1 that depends only on (seed, epoch),
/// so a resumed run sees the same batches as an uninterrupted one.
std::vector<int64_t> epoch_order(int64_t n, uint64_t seed, int64_t epoch);

/// Splits an order into consecutive batches of `batch_size` (the last may be smaller).
std::vector<std::vector<int64_t>> make_batches(const std::vector<int64_t>& order,
                                               int64_t batch_size);

/// Per-column mean and standard deviation of `columns` [N, d]; a standard
/// deviation below `min_std` is replaced by 1 so constant columns pass through.
struct ColumnStats {
  torch::Tensor mean;  ///< [d]
  torch::Tensor std;   ///< [d]
};
ColumnStats column_stats(const torch::Tensor& columns, double min_std = 1e-8);

}  // namespace stablebc::datasets
