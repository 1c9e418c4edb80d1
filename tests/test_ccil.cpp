#include <gtest/gtest.h>
#include <torch/torch.h>

#include "src/augment/ccil.h"
#include "tests/support/test_support.h"

namespace stablebc::augment {
namespace {

TEST(Ccil, CopiesReachTheDemonstratedNextState) {
  torch::manual_seed(0);
  const auto d = datasets::make_dataset(torch::randn({10, 2}, torch::kFloat64), torch::randn({10, 2}, torch::kFloat64),
                                        torch::randn({10, 2}, torch::kFloat64));
  const auto a = ccil_augment(d, {3, 0.2}, 4);
  ASSERT_EQ(a.size(), 40);
  for (int64_t c = 1; c <= 3; ++c) {
    auto x = a.x.narrow(0, 10 * c, 10), u = a.u.narrow(0, 10 * c, 10);
    EXPECT_TRUE(stablebc::testing::all_close(x + u, d.x + d.u, 1e-12));
    EXPECT_TRUE(torch::equal(a.y.narrow(0, 10 * c, 10), d.y));
    const double spread = (x - d.x).std().item<double>();
    EXPECT_GT(spread, 0.1);
    EXPECT_LT(spread, 0.35);
  }
  EXPECT_TRUE(torch::equal(ccil_augment(d, {3, 0.2}, 4).x, a.x));
}

}  // namespace
}  // namespace stablebc::augment
