#include <gtest/gtest.h>
#include <torch/torch.h>

#include "stablebc/augment/ccil.h"
#include "stablebc/common/error.h"
#include "tests/support/test_support.h"

namespace stablebc::augment {
namespace {

class Ccil : public stablebc::testing::SeededTest {};

TEST_F(Ccil, CopiesReachTheDemonstratedNextState) {
  const auto d = datasets::make_dataset(torch::randn({10, 2}, gen, torch::kFloat64),
                                        torch::randn({10, 2}, gen, torch::kFloat64),
                                        torch::randn({10, 2}, gen, torch::kFloat64));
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

#include "stablebc/augment/ccil_learned.h"
#include "stablebc/tasks/intersection_task.h"

namespace stablebc::augment {
namespace {

TEST(CcilLearned, BackwardEulerStatesLeadIntoTheDemonstrations) {
  tasks::IntersectionTask task;
  const auto demos = task.collect(5, 3, nullptr);
  LearnedCcilOptions o;
  o.epochs = 600;
  LearnedCcilReport report;
  const auto a = ccil_learned_augment(demos, o, 1, &report);
  EXPECT_EQ(report.generated, demos.size());
  EXPECT_GT(report.kept, demos.size() / 2);
  ASSERT_EQ(a.size(), demos.size() + report.kept);
  // The car's part of the model is x(t+1) - x(t) = u: from s_G, the demonstrated
  // action must lead (nearly) back to the demonstrated car position.
  const auto generated = a.x.narrow(0, demos.size(), report.kept);
  const auto labels = a.u.narrow(0, demos.size(), report.kept);
  // (each generated state is compared with its nearest demonstrated state)
  const auto err = (generated + labels).unsqueeze(1) - (demos.x).unsqueeze(0);
  const auto nearest = err.norm(2, 2).amin(1);
  EXPECT_LT(nearest.mean().item<double>(), 0.15);
  EXPECT_LT(report.model_mse, 0.1);
}

TEST(CcilLearned, NeedsTransitions) {
  const auto points = datasets::make_dataset(torch::zeros({3, 2}), torch::zeros({3, 2}), torch::zeros({3, 2}));
  EXPECT_THROW(ccil_learned_augment(points, {}, 0), InputError);
}

}  // namespace
}  // namespace stablebc::augment
