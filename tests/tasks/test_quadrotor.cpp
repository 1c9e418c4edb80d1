#include <gtest/gtest.h>
#include <omp.h>
#include <torch/torch.h>

#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "stablebc/models/policy.h"
#include "stablebc/models/torchscript_export.h"
#include "stablebc/common/error.h"
#include "stablebc/common/random.h"
#include "stablebc/dynamics/quadrotor.h"
#include "stablebc/dynamics/quadrotor_model.h"
#include "stablebc/envs/quadrotor_room.h"
#include "stablebc/runner/reproduce.h"
#include "stablebc/reports/summary_report.h"
#include "stablebc/experts/mppi.h"
#include "stablebc/stats/summary.h"
#include "stablebc/tasks/quadrotor_task.h"
#include "tests/support/small_grid.h"
#include "tests/support/test_support.h"

namespace stablebc {
namespace {

using envs::FlightStatus;
using stablebc::testing::TempDir;

TEST(QuadrotorRoom, EulerStepFollowsTheSpecsDynamics) {
  envs::QuadrotorRoomConfig c;
  const envs::QuadState x = {1, 2, 3, 0.5, -0.25, 0.1};
  const envs::QuadAction u = {10.5, 0.2, -0.3};
  const auto n = envs::euler_step(c, x, u);
  EXPECT_DOUBLE_EQ(n[0], 1 + 0.01 * 0.5);
  EXPECT_DOUBLE_EQ(n[1], 2 - 0.01 * 0.25);
  EXPECT_DOUBLE_EQ(n[2], 3 + 0.01 * 0.1);
  EXPECT_DOUBLE_EQ(n[3], 0.5 + 0.01 * 9.81 * std::tan(-0.3));
  EXPECT_DOUBLE_EQ(n[4], -0.25 - 0.01 * 9.81 * std::tan(0.2));
  EXPECT_DOUBLE_EQ(n[5], 0.1 + 0.01 * (10.5 - 9.81));
  const auto clipped = envs::clip_action(c, {20, -1, 1});
  EXPECT_DOUBLE_EQ(clipped[0], 9.81 + 1);
  EXPECT_DOUBLE_EQ(clipped[1], -0.4);
  EXPECT_DOUBLE_EQ(clipped[2], 0.4);
}

TEST(QuadrotorDynamics, TheRoomTheLossAndMppiComputeTheSameStep) {
  // The three users of dynamics/quadrotor_model.h: the room's Euler step
  // (double), the loss's torch dynamics, and MPPI's float arrays with its tan.
  envs::QuadrotorRoomConfig c;
  const dynamics::Quadrotor torch_dynamics;
  auto rng = make_rng(8);
  const int n = 64;
  auto x = torch::empty({n, 6}, torch::kFloat64), u = torch::empty({n, 3}, torch::kFloat64);
  Eigen::ArrayXf thrust(n), roll(n), pitch(n);
  for (int k = 0; k < n; ++k) {
    for (int i = 0; i < 6; ++i) x[k][i] = 5 * uniform01(rng) - 1;
    const auto lo = c.lower_bound(), hi = c.upper_bound();
    for (int i = 0; i < 3; ++i) u[k][i] = lo[i] + (hi[i] - lo[i]) * uniform01(rng);
    thrust[k] = static_cast<float>(u[k][0].item<double>());
    roll[k] = static_cast<float>(u[k][1].item<double>());
    pitch[k] = static_cast<float>(u[k][2].item<double>());
  }
  const auto f = torch_dynamics.f(x, u);
  const auto [ax, ay, az] = dynamics::quadrotor_acceleration(thrust, roll, pitch, static_cast<float>(c.gravity),
                                                             [](const auto& a) { return dynamics::tan_small(a); });
  const Eigen::ArrayXf mppi_a[3] = {ax, ay, az};
  for (int k = 0; k < n; ++k) {
    envs::QuadState xs;
    envs::QuadAction us;
    for (int i = 0; i < 6; ++i) xs[i] = x[k][i].item<double>();
    for (int i = 0; i < 3; ++i) us[i] = u[k][i].item<double>();
    const auto next = envs::euler_step(c, xs, us);
    for (int i = 0; i < 6; ++i)
      EXPECT_NEAR(next[i], xs[i] + c.dt * f[k][i].item<double>(), 1e-12) << "room vs loss, row " << k;
    for (int i = 0; i < 3; ++i)  // single precision
      EXPECT_NEAR(mppi_a[i][k], f[k][3 + i].item<double>(), 2e-5) << "MPPI vs loss, row " << k << ", axis " << i;
  }
  EXPECT_EQ(c.gravity, dynamics::kGravity);
}

TEST(DartNoise, IsTheMeanPerEpisodeCovarianceOfTheLearnersError) {
  // A learner with zero weights acts its output offset (hover: g, 0, 0)
  // everywhere; the labels deviate from it by known amounts.
  const tasks::QuadrotorTaskConfig c;
  models::Policy learner(models::PolicyOptions(6, 0, 3).hidden({4}));
  for (auto& p : learner->parameters()) p.data().zero_();
  learner->set_output_affine(torch::tensor({1.0, 0.4, 0.4}), torch::tensor({c.room.gravity, 0.0, 0.0}));
  const double g = c.room.gravity;
  const auto u = torch::tensor({{g + 0.1, 0.0, 0.0}, {g - 0.1, 0.0, 0.0}, {g, 0.2, 0.1}}, torch::kFloat64);
  const auto data = datasets::make_dataset(torch::ones({3, 6}, torch::kFloat64) * 2.5,
                                           torch::empty({3, 0}, torch::kFloat64), u, {0, 0, 1}, {0, 1, 0});
  const auto sigma = tasks::dart_noise_covariance(learner, c, data);
  // Episode 0: (1/2)(0.01 + 0.01) in (0, 0); episode 1: d = (0, 0.2, 0.1); the mean of the two
  // (to the float32 rounding of the learner's g).
  const double expected[9] = {0.005, 0, 0, 0, 0.02, 0.01, 0, 0.01, 0.005};
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(sigma[static_cast<size_t>(i)], expected[i], 1e-6) << "entry " << i;
}

TEST(QuadrotorRoom, ClassifiesWallsObstaclesGoalAndTimeout) {
  envs::QuadrotorRoomConfig c;
  const double wall[3] = {-0.01, 2, 2}, ceiling[3] = {1, 2, 5.01}, nan_p[3] = {NAN, 2, 2};
  const double in_obstacle[3] = {2.0, 2.5, 2.9}, near_goal[3] = {3.6, 2.5, 2.5}, free[3] = {1, 1, 1};
  EXPECT_EQ(envs::classify(c, wall, 0), FlightStatus::kWall);
  EXPECT_EQ(envs::classify(c, ceiling, 0), FlightStatus::kWall);
  EXPECT_EQ(envs::classify(c, nan_p, 0), FlightStatus::kWall);
  EXPECT_EQ(envs::classify(c, in_obstacle, 0), FlightStatus::kObstacle);
  EXPECT_EQ(envs::classify(c, near_goal, 0), FlightStatus::kReached);
  EXPECT_EQ(envs::classify(c, free, 1499), FlightStatus::kFlying);
  EXPECT_EQ(envs::classify(c, free, 1500), FlightStatus::kTimeout);
  EXPECT_NEAR(envs::obstacle_clearance(c, free), std::sqrt(1.0 + 0.25 + 0.25) - 0.5, 1e-12);

  auto rng = make_rng(3);
  envs::QuadrotorRoom room(c);
  for (int k = 0; k < 50; ++k) {
    room.reset(rng);
    EXPECT_EQ(room.state()[0], 0.2);
    EXPECT_GE(room.state()[1], 0.5);
    EXPECT_LE(room.state()[1], 4.5);
    EXPECT_GE(room.state()[2], 0.5);
    EXPECT_LE(room.state()[2], 4.5);
    EXPECT_EQ(room.state()[3], 0.0);
  }
}

experts::MppiOptions small_mppi() {
  experts::MppiOptions o;
  o.samples = 1000;
  return o;
}

TEST(Mppi, SameSeedSameActionOnAnyThreadCount) {
  envs::QuadrotorRoomConfig c;
  const envs::QuadState x = {0.2, 1.3, 3.1, 0, 0, 0};
  auto run = [&](int threads, uint64_t seed) {
    const int before = omp_get_max_threads();
    omp_set_num_threads(threads);
    experts::MppiExpert e(c, small_mppi(), seed);
    envs::QuadAction a{};
    for (int k = 0; k < 3; ++k) a = e.act(x);
    omp_set_num_threads(before);
    return a;
  };
  const auto one = run(1, 5), two = run(2, 5), other = run(2, 6);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(one[i], two[i]);
  EXPECT_NE(one[1], other[1]);
  // within the bounds
  EXPECT_GE(one[0], 9.81 - 1);
  EXPECT_LE(std::abs(one[1]), 0.4);
}

TEST(Mppi, FliesAroundTheObstaclesToTheGoal) {
  tasks::QuadrotorTaskConfig c;
  c.mppi = small_mppi();
  for (uint64_t stream : {0, 1}) {
    const auto f = tasks::fly_expert(c, 11, stream, 0);
    EXPECT_EQ(f.status, FlightStatus::kReached) << "stream " << stream << " after " << f.states.size();
    EXPECT_LT(f.states.size(), 600u);
    EXPECT_EQ(f.states.size(), f.actions.size());
  }
}

tasks::QuadrotorTask small_task() {
  tasks::QuadrotorTaskConfig c;
  c.mppi.samples = 300;
  c.mppi.horizon = 40;
  return tasks::QuadrotorTask(c);
}

TEST(QuadrotorTask, DemonstrationsAreNestedAndOnlySuccessful) {
  const auto task = small_task();
  std::ostringstream log;
  const auto two = task.collect(2, 4, &log);
  const auto one = task.collect(1, 4, nullptr);
  EXPECT_EQ(two.num_episodes(), 2);
  EXPECT_EQ(two.ny(), 0);
  const auto prefix = datasets::first_episodes(two, 1);
  ASSERT_EQ(prefix.size(), one.size());
  EXPECT_TRUE(torch::equal(prefix.x, one.x));
  EXPECT_TRUE(torch::equal(prefix.u, one.u));
  EXPECT_NE(log.str().find("expert reached the goal from"), std::string::npos);
  EXPECT_THROW(datasets::first_episodes(two, 3), InputError);
}

TEST(QuadrotorTask, DartRoundsAreNestedAndTheFirstIsThePlainExpert) {
  auto task = small_task();
  TempDir dir;
  const auto plain = task.collect(2, 9, nullptr);
  auto rounds = task.rounds_for(12);
  EXPECT_EQ(rounds, (std::vector<int64_t>{5, 10, 12}));
  const auto& quick = task;  // 3-epoch learners: the plumbing, not the noise level
  const auto dart = quick.collect_rounds({2, 3}, 9, dir.file("work"), 3, nullptr);
  EXPECT_EQ(dart.num_episodes(), 3);
  const auto first = datasets::first_episodes(dart, 2);
  EXPECT_TRUE(torch::equal(first.x, plain.x));  // Sigma = 0 in the first round
  EXPECT_TRUE(std::filesystem::exists(dir.file("work/learner_round1/policy.pt")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("work/learner_round2")));  // no learner after the last round
  EXPECT_THROW(quick.collect_rounds({2, 1}, 9, dir.file("w2"), 3, nullptr), UsageError);
}

TEST(QuadrotorTask, EvaluationCountsEveryOutcome) {
  // A policy that only ever hovers: it never reaches the goal; with noise it
  // drifts until it hits something or the clock runs out.
  const auto task = small_task();
  models::Policy policy(models::PolicyOptions(6, 0, 3).hidden({8}).activation(models::Activation::kTanh));
  {
    torch::NoGradGuard g;
    for (auto& p : policy->parameters()) p.zero_();
  }
  policy->set_output_affine(torch::tensor({1.0, 0.4, 0.4}), torch::tensor({9.81, 0.0, 0.0}));
  TempDir dir;
  models::export_policy(policy, {"bc", "quadrotor", "quadrotor"}, dir.file("hover.pt"));
  models::ExportedPolicy exported(dir.file("hover.pt"));
  tasks::EvalOptions o;
  o.rollouts = 6;
  o.plot_path = dir.file("flights.png");
  const auto r = task.evaluate(exported, o);
  ASSERT_EQ(r.scores.size(), 6u);
  EXPECT_EQ(r.mean, 0.0);
  double outcomes = 0;
  for (const auto& [key, value] : r.details)
    if (key == "obstacle_collisions" || key == "wall_collisions" || key == "timeouts") outcomes += value;
  EXPECT_EQ(outcomes, 6.0);
  EXPECT_TRUE(std::filesystem::exists(dir.file("flights.png")));
  // Without noise the hovering policy stays put until the timeout.
  o.action_noise = 0.0;
  o.plot_path.clear();
  const auto still = task.evaluate(exported, o);
  EXPECT_EQ(still.details[5].first, "timeouts");
  EXPECT_EQ(still.details[5].second, 6.0);
}

TEST(QuadrotorTask, ReproduceSharesOnePoolPerRepetition) {
  auto task = small_task();
  TempDir dir;
  auto o = stablebc::testing::small_grid(dir.file("exp"));
  o.demos = {2, 3};
  o.reps = 1;
  o.algorithms = {"bc", "dart"};
  o.rollouts = 2;
  o.epochs = 2;
  std::ostringstream log;
  const auto records = experiments::reproduce(task, o, log);
  EXPECT_EQ(records.size(), 4u);
  experiments::write_summary(task, o.out_dir, records, "", log);
  EXPECT_TRUE(std::filesystem::exists(o.out_dir + "/data/expert_rep0.csv"));
  EXPECT_TRUE(std::filesystem::exists(o.out_dir + "/data/dart_rounds2-3_rep0.csv"));
  EXPECT_FALSE(std::filesystem::exists(o.out_dir + "/data/demos2_rep0.csv"));
  EXPECT_TRUE(std::filesystem::exists(o.out_dir + "/figures/quadrotor_vs_demos.png"));
}

TEST(Stats, WilsonIntervalMatchesTextbookValues) {
  // 0 of 10 and 5 of 10 at 95% (e.g. Newcombe 1998, Table I).
  const auto none = stats::wilson_interval(0, 10);
  EXPECT_NEAR(none.low, 0.0, 1e-12);
  EXPECT_NEAR(none.high, 0.2775, 1e-4);
  const auto half = stats::wilson_interval(5, 10);
  EXPECT_NEAR(half.low, 0.2366, 1e-4);
  EXPECT_NEAR(half.high, 0.7634, 1e-4);
  const auto all = stats::wilson_interval(10, 10);
  EXPECT_NEAR(all.low, 0.7225, 1e-4);
  EXPECT_DOUBLE_EQ(all.high, 1.0);
}

}  // namespace
}  // namespace stablebc
