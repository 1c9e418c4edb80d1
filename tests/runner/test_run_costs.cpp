// What a grid's runs cost: the task's model, corrected by the runs measured,
// and the model's own rule for algorithms that train on more rows.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "stablebc/augment/ccil.h"
#include "stablebc/runner/reproduce.h"
#include "stablebc/runner/run_costs.h"
#include "stablebc/tasks/intersection_task.h"

namespace stablebc::experiments {
namespace {

constexpr double kTol = 1e-9;

TEST(RunCosts, WithNothingMeasuredTheModelStands) {
  const tasks::IntersectionTask task;
  const RunCosts costs(task);
  EXPECT_NEAR(costs.seconds({"stable_bc", 20, 3}), task.estimated_run_seconds("stable_bc", 20), kTol);
}

TEST(RunCosts, AMeasuredAlgorithmAndAmountCostWhatItsRunsTook) {
  const tasks::IntersectionTask task;
  RunCosts costs(task);
  costs.measured({"ccil", 50, 0}, 100);
  costs.measured({"ccil", 50, 1}, 140);
  EXPECT_NEAR(costs.seconds({"ccil", 50, 7}), 120, kTol);
}

TEST(RunCosts, OtherAmountsOfAMeasuredAlgorithmScaleByItsRatioToTheModel) {
  const tasks::IntersectionTask task;
  RunCosts costs(task);
  // ccil took 3x its model, bc half of its: ccil's other amounts follow ccil's ratio.
  costs.measured({"ccil", 50, 0}, 3 * task.estimated_run_seconds("ccil", 50));
  costs.measured({"bc", 50, 0}, 0.5 * task.estimated_run_seconds("bc", 50));
  EXPECT_NEAR(costs.seconds({"ccil", 100, 0}), 3 * task.estimated_run_seconds("ccil", 100), 1e-6);
  EXPECT_NEAR(costs.seconds({"bc", 100, 0}), 0.5 * task.estimated_run_seconds("bc", 100), 1e-6);
}

TEST(RunCosts, AnAlgorithmNotMeasuredScalesByEveryMeasuredRun) {
  const tasks::IntersectionTask task;
  RunCosts costs(task);
  const double a = task.estimated_run_seconds("bc", 5), b = task.estimated_run_seconds("ccil", 20);
  costs.measured({"bc", 5, 0}, 2 * a);
  costs.measured({"ccil", 20, 0}, 4 * b);
  const double ratio = (2 * a + 4 * b) / (a + b);
  EXPECT_NEAR(costs.seconds({"stable_bc", 10, 0}), ratio * task.estimated_run_seconds("stable_bc", 10), 1e-6);
}

TEST(RunCosts, MeasuredCostsOrderTheRunsOfOneAmount) {
  const tasks::IntersectionTask task;
  RunCosts costs(task);
  // The model puts Stable-BC first at an amount; measured, BC is the costlier here.
  ASSERT_GT(task.estimated_run_seconds("stable_bc", 5), task.estimated_run_seconds("bc", 5));
  costs.measured({"bc", 5, 0}, 1000);
  costs.measured({"stable_bc", 5, 0}, 10);
  std::vector<RunKey> runs{{"stable_bc", 5, 1}, {"bc", 5, 1}, {"stable_bc", 2, 0}};
  schedule_runs(costs, runs);
  std::vector<std::string> ids;
  for (const auto& k : runs) ids.push_back(k.id());
  EXPECT_EQ(ids, (std::vector<std::string>{"stable_bc/demos2_rep0", "bc/demos5_rep1", "stable_bc/demos5_rep1"}));
}

TEST(RunCostModel, CcilCostsItsLossOnItsRowsPerDemonstratedRow) {
  // CCIL trains on the pairs and their copies: a plain run of its loss on as many rows.
  const tasks::IntersectionTask task;
  const auto rows = 1 + augment::CcilOptions{}.copies;
  EXPECT_NEAR(task.estimated_run_seconds("ccil", 25), task.estimated_run_seconds("bc", 25 * rows), 1e-6);
  EXPECT_NEAR(task.estimated_run_seconds("ccil_stable_bc", 25), task.estimated_run_seconds("stable_bc", 25 * rows),
              1e-6);
}

}  // namespace
}  // namespace stablebc::experiments
