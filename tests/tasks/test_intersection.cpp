#include <gtest/gtest.h>
#include <torch/torch.h>

#include "stablebc/models/torchscript_export.h"
#include "stablebc/common/error.h"
#include "stablebc/common/random.h"
#include "stablebc/envs/intersection.h"
#include "stablebc/experts/intersection_expert.h"
#include "stablebc/tasks/intersection_task.h"
#include "tests/support/test_support.h"

namespace stablebc::tasks {
namespace {

using envs::Vec2;
using stablebc::testing::TempDir;

TEST(IntersectionCost, MatchesEquationS1) {
  // Moving 1 m straight at the goal from 5 m away, away from the other car:
  // goal term -1, distance term 0.75 * (2 - 3).
  const double c = envs::intersection_cost({0, 0}, {1, 0}, {-2, 0}, {5, 0}, 0.75);
  EXPECT_NEAR(c, -1.0 + 0.75 * (2.0 - 3.0), 1e-12);
  EXPECT_NEAR(envs::intersection_cost({0, 0}, {0, 0}, {3, 4}, {5, 0}, 0.75), 0.0, 1e-12);
}

TEST(Intersection, ExpertDrivesTowardsItsGoal) {
  envs::Intersection env({}, envs::IntersectionTest::kAsTrained);
  auto rng = make_rng(1);
  double progress = 0;
  for (int k = 0; k < 50; ++k) {
    env.reset(rng);
    const double before = (env.car() - env.config().car_goal).norm();
    while (!env.done()) env.step(experts::intersection_car_action(env, rng), rng);
    progress += before - (env.car() - env.config().car_goal).norm();
  }
  // At most 1 m per step: 20 steps bring the car at most 20 m closer.
  EXPECT_GT(progress / 50, 10.0);
}

TEST(Intersection, TestThreeStartsOutsideTheTrainingRegion) {
  envs::Intersection train({}, envs::IntersectionTest::kAsTrained);
  envs::Intersection shifted({}, envs::IntersectionTest::kNewStarts);
  auto rng = make_rng(2);
  int above = 0;
  for (int k = 0; k < 200; ++k) {
    train.reset(rng);
    EXPECT_LE(std::abs(train.car().y), 10.0);
    shifted.reset(rng);
    EXPECT_GE(std::abs(shifted.car().y), 10.0);
    EXPECT_LE(std::abs(shifted.car().y), 15.0);
    above += shifted.car().y > 0;
  }
  EXPECT_GT(above, 60);
  EXPECT_LT(above, 140);
}

TEST(Intersection, HumanWhoIgnoresTheCarIsNotPushedAway) {
  // The car sits just north-east of the human; an interactive human trades goal
  // progress for distance, one who ignores the car heads for its goal.
  IntersectionTask task;
  double gap_interactive = 0, gap_ignoring = 0;
  for (auto [test, gap] : {std::pair{envs::IntersectionTest::kAsTrained, &gap_interactive},
                           std::pair{envs::IntersectionTest::kNewHuman, &gap_ignoring}}) {
    envs::Intersection env({}, test);
    auto rng = make_rng(3);
    for (int k = 0; k < 200; ++k) {
      env.reset(rng);
      const Vec2 before = env.human();
      env.step({0, 0}, rng);
      *gap += (env.human() - env.car()).norm() - (before - env.car()).norm();
    }
  }
  EXPECT_GT(gap_interactive, gap_ignoring);
}

TEST(IntersectionTask, CollectWritesOneEpisodePerDemonstration) {
  IntersectionTask task;
  const auto d = task.collect(4, 5, nullptr);
  EXPECT_EQ(d.size(), 80);
  EXPECT_EQ(d.num_episodes(), 4);
  EXPECT_EQ(d.t[19], 19);
  EXPECT_EQ(d.episode[20], 1);
  EXPECT_LE(d.u.norm(2, 1).max().item<double>(), 1.0 + 1e-12);
  // Consecutive rows of an episode follow x(t+1) = x(t) + u(t).
  EXPECT_TRUE(torch::allclose(d.x[1], d.x[0] + d.u[0]));
  const auto again = task.collect(4, 5, nullptr);
  EXPECT_TRUE(torch::equal(again.u, d.u));
  EXPECT_FALSE(torch::equal(task.collect(4, 6, nullptr).u, d.u));
}

TEST(IntersectionTask, CcilAlgorithmsTrainOnAugmentedData) {
  IntersectionTask task;
  const auto d = task.collect(2, 1, nullptr);
  EXPECT_EQ(task.training_data("bc", d, 0).size(), 40);
  EXPECT_EQ(task.training_data("ccil", d, 0).size(), 160);
  EXPECT_EQ(task.training_data("ccil_stable_bc", d, 0).size(), 160);
  EXPECT_EQ(task.train_config("ccil_stable_bc").loss, training::Loss::kStableBC);
  EXPECT_EQ(task.train_config("ccil").loss, training::Loss::kBC);
  EXPECT_THROW_WITH(task.train_config("dart"), UsageError, "no algorithm 'dart'");
}

TEST(IntersectionTask, EvaluationIsSeededAndRejectsOtherDimensions) {
  TempDir dir;
  models::Policy p(models::PolicyOptions(2, 2, 2).hidden({8}));
  models::export_policy(p, {"bc", "single_integrator", "intersection"}, dir.file("p.pt"));
  models::ExportedPolicy policy(dir.file("p.pt"));
  IntersectionTask task;
  EvalOptions o;
  o.rollouts = 5;
  o.seed = 9;
  const auto a = task.evaluate(policy, o), b = task.evaluate(policy, o);
  EXPECT_EQ(a.scores, b.scores);
  EXPECT_EQ(a.scores.size(), 5u);
  o.test_case = 4;
  EXPECT_THROW_WITH(task.evaluate(policy, o), UsageError, "--test-case");

  models::Policy quad(models::PolicyOptions(6, 0, 3).hidden({8}));
  models::export_policy(quad, {"bc", "quadrotor", "quadrotor"}, dir.file("q.pt"));
  models::ExportedPolicy wrong(dir.file("q.pt"));
  o.test_case = 1;
  EXPECT_THROW_WITH(task.evaluate(wrong, o), InputError, "q.pt", "nx=6, ny=0, nu=3", "expected nx=2");
}

}  // namespace
}  // namespace stablebc::tasks
