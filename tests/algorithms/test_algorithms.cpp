// The algorithm registry: every descriptor is consistent with the others, and
// the tasks train what the descriptors say.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <set>

#include "stablebc/algorithms/algorithm.h"
#include "stablebc/common/error.h"
#include "stablebc/tasks/task.h"
#include "tests/support/test_support.h"

namespace stablebc::algorithms {
namespace {

TEST(AlgorithmRegistry, NamesAreUniqueAndEveryReferenceResolves) {
  std::set<std::string> names;
  for (const auto& a : all_algorithms()) {
    EXPECT_TRUE(names.insert(a.name).second) << "duplicate " << a.name;
    EXPECT_FALSE(a.label.empty()) << a.name;
    EXPECT_GT(a.relative_cost, 0) << a.name;
    EXPECT_GE(a.row_factor, 1) << a.name;
  }
  for (const auto& a : all_algorithms()) {
    for (const auto& b : a.compared_with) {
      EXPECT_TRUE(names.count(b)) << a.name << " is compared with unknown " << b;
      EXPECT_NE(b, a.name);
    }
    if (!a.learned_dynamics_variant.empty()) {
      EXPECT_TRUE(names.count(a.learned_dynamics_variant)) << a.name;
    }
  }
  EXPECT_THROW_WITH(find_algorithm("sbc"), UsageError, "unknown algorithm 'sbc'", "stable_bc");
  EXPECT_EQ(with_ccil_dynamics("ccil", "learned"), "ccil_learned");
  EXPECT_EQ(with_ccil_dynamics("bc", "learned"), "bc");
  EXPECT_EQ(with_ccil_dynamics("ccil", "known"), "ccil");
  EXPECT_THROW_WITH(with_ccil_dynamics("ccil", "guessed"), UsageError, "known or learned");
}

TEST(AlgorithmRegistry, EveryTaskOffersOnlyRegisteredAlgorithmsAndTrainsTheirLoss) {
  for (const auto& name : tasks::task_list()) {
    const auto task = tasks::make_task(name);
    for (const auto& alg : task->algorithms()) {
      SCOPED_TRACE(name + " / " + alg);
      const auto& a = find_algorithm(alg);
      const auto c = task->train_config(alg);
      EXPECT_EQ(c.loss, a.loss);
      EXPECT_EQ(c.algorithm, alg);
    }
    EXPECT_THROW_WITH(task->train_config("no_such"), UsageError, "no algorithm 'no_such'");
  }
  const auto hockey = tasks::make_task("air_hockey");
  EXPECT_EQ(hockey->train_config("stable_bc_no_a2").trainer.loss.lambda_a2, 0.0);
  EXPECT_GT(hockey->train_config("stable_bc").trainer.loss.lambda_a2, 0.0);
}

TEST(BcStateNoise, PerturbsTheStatesAndKeepsTheLabels) {
  const auto task = tasks::make_task("intersection");
  const auto demos = task->collect(2, 1, nullptr);
  const auto data = task->training_data("bc_state_noise", demos, 4);
  ASSERT_EQ(data.size(), 4 * demos.size());
  const int64_t n = demos.size();
  for (int64_t c = 1; c < 4; ++c) {
    const auto x = data.x.narrow(0, c * n, n), u = data.u.narrow(0, c * n, n), y = data.y.narrow(0, c * n, n);
    EXPECT_TRUE(torch::equal(u, demos.u)) << "copy " << c;
    EXPECT_TRUE(torch::equal(y, demos.y)) << "copy " << c;
    const double std = (x - demos.x).std().item<double>();
    EXPECT_NEAR(std, 0.2, 0.03) << "copy " << c;
  }
  // The same seed gives the same copies; another seed other copies.
  EXPECT_TRUE(torch::equal(data.x, task->training_data("bc_state_noise", demos, 4).x));
  EXPECT_FALSE(torch::equal(data.x, task->training_data("bc_state_noise", demos, 5).x));
  EXPECT_EQ(task->train_config("bc_state_noise").loss, Loss::kBC);
}

}  // namespace
}  // namespace stablebc::algorithms
