#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <set>

#include "stablebc/common/error.h"
#include "stablebc/datasets/batching.h"

namespace stablebc::datasets {
namespace {

Dataset episodes_dataset(int64_t episodes, int64_t steps) {
  const int64_t n = episodes * steps;
  std::vector<int64_t> ep(n), t(n);
  for (int64_t i = 0; i < n; ++i) ep[i] = i / steps, t[i] = i % steps;
  auto x = torch::arange(n, torch::kFloat64).unsqueeze(1);
  return make_dataset(x, torch::zeros({n, 0}), x.clone(), ep, t);
}

TEST(Batching, SplitKeepsEpisodesWholeAndIsSeeded) {
  const auto d = episodes_dataset(10, 4);
  const auto s = split_by_episode(d, 0.2, 5);
  EXPECT_EQ(s.validation.num_episodes(), 2);
  EXPECT_EQ(s.train.num_episodes(), 8);
  EXPECT_EQ(s.train.size() + s.validation.size(), d.size());
  std::set<int64_t> train_ids(s.train.episode.begin(), s.train.episode.end());
  for (auto e : s.validation.episode) EXPECT_EQ(train_ids.count(e), 0u);
  const auto again = split_by_episode(d, 0.2, 5);
  EXPECT_EQ(again.validation.episode, s.validation.episode);
  EXPECT_EQ(split_by_episode(d, 0.0, 5).validation.size(), 0);
  EXPECT_THROW(split_by_episode(episodes_dataset(1, 4), 0.2, 0), InputError);
}

TEST(Batching, EpochOrderIsAPermutationFixedBySeedAndEpoch) {
  const auto a = epoch_order(100, 1, 3);
  auto sorted = a;
  std::sort(sorted.begin(), sorted.end());
  for (int64_t i = 0; i < 100; ++i) EXPECT_EQ(sorted[i], i);
  EXPECT_EQ(a, epoch_order(100, 1, 3));
  EXPECT_NE(a, epoch_order(100, 1, 4));
  EXPECT_NE(a, epoch_order(100, 2, 3));
}

TEST(Batching, BatchesCoverEveryRowOnce) {
  const auto b = make_batches(epoch_order(23, 0, 1), 5);
  ASSERT_EQ(b.size(), 5u);
  EXPECT_EQ(b.back().size(), 3u);
  std::set<int64_t> seen;
  for (const auto& batch : b) seen.insert(batch.begin(), batch.end());
  EXPECT_EQ(seen.size(), 23u);
}

TEST(Batching, ColumnStatsLeaveConstantColumnsAlone) {
  auto cols = torch::tensor({{1.0, 5.0}, {3.0, 5.0}}, torch::kFloat64);
  const auto s = column_stats(cols);
  EXPECT_DOUBLE_EQ(s.mean[0].item<double>(), 2.0);
  EXPECT_DOUBLE_EQ(s.std[0].item<double>(), 1.0);
  EXPECT_DOUBLE_EQ(s.std[1].item<double>(), 1.0);  // constant: replaced by 1
}

}  // namespace
}  // namespace stablebc::datasets
