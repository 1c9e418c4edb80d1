#include "stablebc/datasets/batching.h"

#include <torch/types.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "stablebc/common/error.h"
#include "stablebc/common/random.h"

namespace stablebc::datasets {

Split split_by_episode(const Dataset& data, double val_fraction, uint64_t seed) {
  if (!(val_fraction >= 0.0 && val_fraction < 1.0))
    throw InputError("validation fraction must be in [0, 1), got " +
                                std::to_string(val_fraction));
  if (val_fraction == 0.0) return {data, data.select({})};
  const std::set<int64_t> ids_set(data.episode.begin(), data.episode.end());
  const std::vector<int64_t> ids(ids_set.begin(), ids_set.end());
  const int64_t n_ep = static_cast<int64_t>(ids.size());
  if (n_ep < 2)
    throw InputError("a validation split needs at least 2 episodes, the data has " +
                                std::to_string(n_ep));
  int64_t n_val = static_cast<int64_t>(std::llround(val_fraction * static_cast<double>(n_ep)));
  n_val = std::clamp<int64_t>(n_val, 1, n_ep - 1);
  auto rng = make_rng(seed, SeedPurpose::kValidationSplit);
  const auto order = permutation(rng, n_ep);
  std::set<int64_t> val_ids;
  for (int64_t i = 0; i < n_val; ++i) val_ids.insert(ids[order[i]]);
  std::vector<int64_t> train_rows, val_rows;
  for (int64_t r = 0; r < data.size(); ++r)
    (val_ids.count(data.episode[r]) ? val_rows : train_rows).push_back(r);
  return {data.select(train_rows), data.select(val_rows)};
}

std::vector<int64_t> epoch_order(int64_t n, uint64_t seed, int64_t epoch) {
  auto rng = make_rng(seed, SeedPurpose::kShuffle, {static_cast<uint64_t>(epoch)});
  return permutation(rng, n);
}

std::vector<std::vector<int64_t>> make_batches(const std::vector<int64_t>& order,
                                               int64_t batch_size) {
  if (batch_size <= 0) throw InputError("batch size must be positive");
  std::vector<std::vector<int64_t>> batches;
  for (size_t start = 0; start < order.size(); start += static_cast<size_t>(batch_size)) {
    const size_t end = std::min(order.size(), start + static_cast<size_t>(batch_size));
    batches.emplace_back(order.begin() + static_cast<std::ptrdiff_t>(start),
                         order.begin() + static_cast<std::ptrdiff_t>(end));
  }
  return batches;
}

ColumnStats column_stats(const torch::Tensor& columns, double min_std) {
  TORCH_CHECK(columns.dim() == 2 && columns.size(0) > 0,
              "column_stats: expected a non-empty [N, d] tensor, got ", columns.sizes());
  auto mean = columns.mean(0);
  auto std = columns.size(0) > 1 ? columns.std(0, /*unbiased=*/false) : torch::ones_like(mean);
  std = torch::where(std < min_std, torch::ones_like(std), std);
  return {mean, std};
}

}  // namespace stablebc::datasets
