// The seed scheme: one function from (base, purpose, indices) to a seed.
#include <gtest/gtest.h>

#include <cstdint>
#include <set>

#include "stablebc/common/seed.h"

namespace stablebc {
namespace {

TEST(DeriveSeed, IsPinnedByTheCommittedRecords) {
  // results/paper/intersection/runs/bc/demos2_rep0.json trained with seed
  // 8181361038691905571: the training seed of repetition 0 under base 0.
  // A change here changes every committed result.
  EXPECT_EQ(derive_seed(0, SeedPurpose::kRunTraining, {0}), 8181361038691905571ull);
  static_assert(derive_seed(0, SeedPurpose::kRunTraining, {0}) == 8181361038691905571ull, "usable at compile time");
}

TEST(DeriveSeed, EveryInputAndTheIndicesOrderMatter) {
  const uint64_t s = derive_seed(7, SeedPurpose::kRunData, {5, 2});
  EXPECT_EQ(s, derive_seed(7, SeedPurpose::kRunData, {5, 2}));
  EXPECT_NE(s, derive_seed(8, SeedPurpose::kRunData, {5, 2}));
  EXPECT_NE(s, derive_seed(7, SeedPurpose::kRunEvaluation, {5, 2}));
  EXPECT_NE(s, derive_seed(7, SeedPurpose::kRunData, {2, 5}));
  EXPECT_NE(s, derive_seed(7, SeedPurpose::kRunData, {5}));
  EXPECT_NE(s, derive_seed(7, SeedPurpose::kRunData, {5, 2, 0}));
  EXPECT_NE(derive_seed(7, SeedPurpose::kRunData), derive_seed(7, SeedPurpose::kRunData, {0}));
}

TEST(DeriveSeed, NoCollisionsOverAGridsWorthOfIndices) {
  // Every (purpose, amount, repetition) seed of a grid far larger than the paper's.
  std::set<uint64_t> seen;
  size_t n = 0;
  for (auto purpose : {SeedPurpose::kRunData, SeedPurpose::kRunTraining, SeedPurpose::kRunEvaluation})
    for (uint64_t demos = 0; demos < 100; ++demos)
      for (uint64_t rep = 0; rep < 100; ++rep, ++n) seen.insert(derive_seed(0, purpose, {demos, rep}));
  EXPECT_EQ(seen.size(), n);
}

}  // namespace
}  // namespace stablebc
