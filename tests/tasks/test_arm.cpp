#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "stablebc/common/error.h"
#include "stablebc/common/random.h"
#include "stablebc/envs/arm.h"
#include "stablebc/experts/arm_expert.h"
#include "stablebc/tasks/arm_task.h"
#include "tests/support/test_support.h"

namespace stablebc {
namespace {

using envs::ArmMode;
using envs::Joints;
using envs::PandaModel;
using envs::Vec3;
using stablebc::testing::TempDir;

double dist(const Vec3& a, const Vec3& b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }

TEST(ArmKinematics, MatchesThePandasPublishedPoses) {
  // q = 0: the flange straight above the base, 0.088 m forward (a7), at
  // d1 + d3 + d5 - flange = 0.926 m; the hand's TCP 0.1034 m below it.
  const auto zero = envs::panda_forward_kinematics({0, 0, 0, 0, 0, 0, 0});
  EXPECT_NEAR(dist(zero.point[7], {0.088, 0, 0.926}), 0, 1e-9);
  EXPECT_NEAR(dist(zero.point[8], {0.088, 0, 0.8226}), 0, 1e-9);
  EXPECT_NEAR(dist(zero.point[0], {0, 0, 0.333}), 0, 1e-12);
  EXPECT_NEAR(dist(zero.point[3], {0.0825, 0, 0.649}), 0, 1e-9);
  // The ready posture: libfranka's home pose, the TCP at (0.307, 0, 0.487).
  const auto ready = envs::panda_forward_kinematics({0, -M_PI / 4, 0, -3 * M_PI / 4, 0, M_PI / 2, M_PI / 4});
  EXPECT_NEAR(dist(ready.point[7], {0.30689, 0, 0.59028}), 0, 1e-4);
  EXPECT_NEAR(dist(ready.point[8], {0.30689, 0, 0.48688}), 0, 1e-4);
  // Joint 1 turns the whole arm about z.
  const auto turned = envs::panda_forward_kinematics({M_PI / 2, -M_PI / 4, 0, -3 * M_PI / 4, 0, M_PI / 2, M_PI / 4});
  EXPECT_NEAR(dist(turned.point[8], {0, 0.30689, 0.48688}), 0, 1e-4);
}

TEST(ArmKinematics, SimulatorAndJacobianAgreeWithTheFormulas) {
  envs::ArmSim sim;
  auto rng = make_rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    Joints q{};
    for (size_t i = 0; i < q.size(); ++i)
      q[i] = PandaModel::q_min[i] + (PandaModel::q_max[i] - PandaModel::q_min[i]) * uniform01(rng);
    sim.reset(q, {0.5, 0, 0.3}, {0.5, 0.5, 0.3});
    const auto pose = envs::panda_forward_kinematics(q);
    EXPECT_NEAR(dist(sim.tool_point(), pose.point[8]), 0, 1e-9) << "trial " << trial;
    // Jacobian of the tool point against central differences.
    const auto j = envs::point_jacobian(pose, pose.point[8], 6);
    for (size_t i = 0; i < 7; ++i) {
      Joints hi = q, lo = q;
      hi[i] += 1e-6, lo[i] -= 1e-6;
      const auto ph = envs::panda_forward_kinematics(hi).point[8], pl = envs::panda_forward_kinematics(lo).point[8];
      for (size_t a = 0; a < 3; ++a) EXPECT_NEAR(j[7 * a + i], (ph[a] - pl[a]) / 2e-6, 1e-6);
    }
  }
}

TEST(ArmSim, KeepsTheJointAndVelocityLimits) {
  envs::ArmSim sim;
  Joints beyond{};
  for (size_t i = 0; i < beyond.size(); ++i) beyond[i] = PandaModel::q_max[i] + 1.0;
  sim.reset(beyond, {0.5, 0, 0.3}, {-0.5, 0.5, 0.3});
  for (size_t i = 0; i < 7; ++i) EXPECT_DOUBLE_EQ(sim.q()[i], PandaModel::q_max[i]);
  // A command far past the velocity limits (and a NaN) is clipped: the joints
  // move no faster than their limits, and the NaN joint holds still.
  sim.reset(experts::arm_ready_posture(), {0.5, 0, 0.3}, {-0.5, 0.5, 0.3});
  const auto q0 = sim.q();
  sim.step({10, -10, 10, NAN, -10, 10, -10});
  for (size_t i = 0; i < 7; ++i) EXPECT_LE(std::abs(sim.qdot()[i]), PandaModel::qdot_max[i] * 1.001) << "joint " << i;
  EXPECT_NEAR(sim.q()[3], q0[3], 0.03);  // held by its servo, but for the lag under the others' motion
  EXPECT_GT(sim.q()[0] - q0[0], 0.05);  // it does move, at about the limit
  // Acceleration mode: the velocity limits hold under a long saturated command.
  envs::ArmConfig accel;
  accel.mode = ArmMode::kAcceleration;
  envs::ArmSim fast(accel);
  fast.reset(experts::arm_ready_posture(), {0.5, 0, 0.3}, {-0.5, 0.5, 0.3});
  for (int k = 0; k < 10; ++k) fast.step({100, 0, 0, 0, 0, 0, 0});
  EXPECT_LE(std::abs(fast.qdot()[0]), PandaModel::qdot_max[0] * 1.001);
  EXPECT_GT(std::abs(fast.qdot()[0]), 0.9 * PandaModel::qdot_max[0]);
  // The joint limit holds when driven into it.
  for (int k = 0; k < 60; ++k) fast.step({100, 0, 0, 0, 0, 0, 0});
  EXPECT_LE(fast.q()[0], PandaModel::q_max[0] + 0.02);
}

TEST(ArmSim, ReportsTouchingTheObstacleAndItsClearance) {
  envs::ArmSim sim;
  const auto q = experts::arm_ready_posture();
  const auto tool = envs::panda_forward_kinematics(q).point[8];
  sim.reset(q, {0.5, 0, 0.3}, {tool[0], tool[1] + 0.5, tool[2]});
  EXPECT_FALSE(sim.touched_obstacle());
  EXPECT_NEAR(sim.least_clearance(), 0.5 - 0.045 - 0.08, 2e-3);  // the hand capsule's side
  sim.reset(q, {0.5, 0, 0.3}, {tool[0], tool[1] + 0.1, tool[2]});  // overlapping the hand
  sim.step({0, 0, 0, 0, 0, 0, 0});
  EXPECT_TRUE(sim.touched_obstacle());
  EXPECT_LT(sim.least_clearance(), 0);
}

TEST(ArmSim, APushMovesTheHandAndTheServoStopsItThere) {
  envs::ArmSim sim;
  const auto q = experts::arm_ready_posture();
  sim.reset(q, {0.5, 0, 0.3}, {-0.5, 0.5, 0.3});
  const auto before = sim.tool_point();
  sim.push({0, 60, 0}, 0.2);
  double most = 0;
  for (int k = 0; k < 4; ++k) {
    sim.step({0, 0, 0, 0, 0, 0, 0});
    most = std::max(most, dist(sim.tool_point(), before));
  }
  EXPECT_GT(most, 0.02);  // a push moves the hand by centimetres
  EXPECT_GT(sim.tool_point()[1], before[1]);
  // Zero commanded velocity after the push: the arm stops where it was pushed to.
  for (int k = 0; k < 10; ++k) sim.step({0, 0, 0, 0, 0, 0, 0});
  for (size_t i = 0; i < 7; ++i) EXPECT_NEAR(sim.qdot()[i], 0, 0.02);
}

TEST(ArmTask, EachTestConditionChangesWhatItSays) {
  const tasks::ArmTask task(ArmMode::kVelocity);
  const auto& c = task.config();
  const auto ready = experts::arm_ready_posture();
  for (uint64_t k = 0; k < 200; ++k) {
    for (int test = 1; test <= 4; ++test) {
      auto rng = make_rng(9, SeedPurpose::kRollout, {static_cast<uint64_t>(test), k});
      const auto s = task.draw_scene(test, rng);
      EXPECT_EQ(s.push_step >= 0, test == 3);
      int outside = 0;
      for (size_t i = 0; i < 7; ++i) {
        const double off = std::abs(s.start[i] - ready[i]);
        if (test == 2) outside += off >= c.outside_min - 1e-12 || std::abs(s.start[i] - PandaModel::q_min[i]) < 0.06 ||
                                  std::abs(s.start[i] - PandaModel::q_max[i]) < 0.06;
        else EXPECT_LE(off, c.start_spread + 1e-12);
      }
      if (test == 2) {
        EXPECT_EQ(outside, 7);
      }
      EXPECT_EQ(c.goal_box.contains(s.goal), test != 4);
      EXPECT_LE(dist(s.goal, {0, 0, 0.333}), test == 4 ? c.reach : 1.0);
      EXPECT_GE(dist(s.obstacle, s.goal), c.goal_keepout);
      if (test == 3) {
        EXPECT_NEAR(std::hypot(s.push_force[0], s.push_force[1], s.push_force[2]), c.push_force, 1e-9);
        EXPECT_GE(s.push_step, 10);
        EXPECT_LE(s.push_step, 40);
      }
    }
  }
}

TEST(ArmTask, AboutTheSetShareOfScenesPutTheObstacleInTheWay) {
  // near_path_probability of the scenes, in every test: a goal box too close
  // to the starts for near_path_length would leave few scenes whose path can
  // hold the obstacle, and those few goals in one corner.
  const tasks::ArmTask task(ArmMode::kVelocity);
  const auto& c = task.config();
  for (int test = 1; test <= 4; ++test) {
    int near = 0;
    const int draws = 400;
    for (int k = 0; k < draws; ++k) {
      auto rng = make_rng(11, SeedPurpose::kRollout, {static_cast<uint64_t>(test), static_cast<uint64_t>(k)});
      const auto s = task.draw_scene(test, rng);
      if (!s.near_path) continue;
      ++near;
      const auto p0 = envs::panda_forward_kinematics(s.start, c.arm.tool).point[8];
      EXPECT_GE(dist(s.goal, p0), c.near_path_length) << "test " << test << ", scene " << k;
    }
    // 0.4 set; the placements that fail their checks lower it a little (SE 0.025 at 400)
    EXPECT_GE(near, 0.32 * draws) << "test " << test;
    EXPECT_LE(near, 0.45 * draws) << "test " << test;
  }
}

TEST(ArmTask, TheExpertReachesItsGoalsInBothModes) {
  for (const auto mode : {ArmMode::kVelocity, ArmMode::kAcceleration}) {
    const tasks::ArmTask task(mode);
    tasks::EvalOptions o;
    o.rollouts = 30;
    o.seed = 3;
    ASSERT_EQ(task.expert_evaluation(), &task);  // what eval --expert asks for
    const auto r = task.expert_evaluation()->evaluate_expert(o);
    std::string details;
    for (const auto& [k, v] : r.details) details += " " + k + " " + std::to_string(v);
    EXPECT_GE(r.mean, 0.9) << envs::to_string(mode) << ":" << details;
  }
}

TEST(ArmTask, TestActionNoiseReachesTheExpertAsItDoesAPolicy) {
  // eval --expert --action-noise: the same seeded noise on the expert's
  // commands; none by default.
  const tasks::ArmTask task(ArmMode::kVelocity);
  tasks::EvalOptions o;
  o.rollouts = 6;
  o.seed = 4;
  const auto distance = [&](double noise) {
    o.action_noise = noise;
    const auto r = task.evaluate_expert(o);
    for (const auto& [k, v] : r.details)
      if (k == "mean_final_distance_m") return v;
    ADD_FAILURE() << "no mean_final_distance_m";
    return 0.0;
  };
  const double plain = distance(-1), noisy = distance(0.5);
  EXPECT_NE(plain, noisy);
  EXPECT_EQ(distance(0.5), noisy);  // seeded
  EXPECT_EQ(distance(0.0), plain);
  o.action_noise = std::nan("");
  EXPECT_THROW(task.evaluate_expert(o), UsageError);
}

TEST(ArmTask, FilmsTheFirstRolloutInMujocosRenderer) {
  // eval --video: a .png is five moments of the first rollout side by side
  // (with a push: the start, the push under way, its end, a second later, the
  // end), an .avi every control step; anything else is refused by name.
  TempDir dir;
  const tasks::ArmTask task(ArmMode::kVelocity);
  tasks::EvalOptions o;
  o.rollouts = 2;
  o.seed = 5;
  o.test_case = 3;
  o.video_path = dir.file("film/strip.png");
  const auto with_film = task.evaluate_expert(o);
  const cv::Mat strip = cv::imread(o.video_path);
  ASSERT_FALSE(strip.empty());
  EXPECT_EQ(strip.cols, 5 * 400);
  EXPECT_EQ(strip.rows, 340 + 30);
  // The push's orange arrow is in the second moment (the push under way) and in no other.
  const auto orange = [&](int panel) {
    int n = 0;
    for (int r = 30; r < strip.rows; ++r)
      for (int c = panel * 400; c < (panel + 1) * 400; ++c) {
        const auto& p = strip.at<cv::Vec3b>(r, c);  // BGR
        n += p[2] > 200 && p[1] > 80 && p[1] < 190 && p[0] < 80;
      }
    return n;
  };
  EXPECT_GT(orange(1), 30);
  for (int panel : {0, 2, 3, 4}) EXPECT_EQ(orange(panel), 0) << "moment " << panel + 1;
  // Filming changes nothing of the evaluation.
  auto plain = o;
  plain.video_path.clear();
  EXPECT_EQ(task.evaluate_expert(plain).scores, with_film.scores);
  // Without a push, the quarters of the episode: five moments again.
  o.test_case = 1;
  o.video_path = dir.file("strip1.png");
  task.evaluate_expert(o);
  EXPECT_EQ(cv::imread(o.video_path).cols, 5 * 400);
  o.rollouts = 1;
  o.video_path = dir.file("roll.avi");
  task.evaluate_expert(o);
  EXPECT_GT(std::filesystem::file_size(o.video_path), 10000u);
  EXPECT_FALSE(std::filesystem::exists(dir.file(".roll.partial.avi")));
  o.video_path = dir.file("roll.mp4");
  EXPECT_THROW_WITH(task.evaluate_expert(o), UsageError, ".avi", ".png", "roll.mp4");
  EXPECT_FALSE(std::filesystem::exists(o.video_path));
}

TEST(ArmTask, CollectsNestedDemonstrationsOfItsDimensions) {
  const tasks::ArmTask task(ArmMode::kAcceleration);
  const auto three = task.collect(3, 7, nullptr), two = task.collect(2, 7, nullptr);
  EXPECT_EQ(three.nx(), 14);
  EXPECT_EQ(three.ny(), 6);
  EXPECT_EQ(three.nu(), 7);
  EXPECT_EQ(three.size(), 3 * task.steps());
  EXPECT_TRUE(torch::equal(three.x.narrow(0, 0, two.size()), two.x));
  EXPECT_TRUE(torch::equal(three.u.narrow(0, 0, two.size()), two.u));
  // y is the goal and the obstacle, constant over an episode
  EXPECT_TRUE(torch::equal(three.y[0], three.y[task.steps() - 1]));
}

TEST(ArmTask, CcilRelabelsWithTheControlStep) {
  const tasks::ArmTask task(ArmMode::kVelocity);
  const auto demos = task.collect(1, 2, nullptr);
  const auto data = task.training_data("ccil", demos, 4);
  ASSERT_EQ(data.size(), 4 * demos.size());
  // A perturbed copy still reaches the demonstrated next state in one step:
  // x' + step u' = x + step u.
  const double step = task.config().arm.period();
  const auto copy_x = data.x.narrow(0, demos.size(), demos.size()), copy_u = data.u.narrow(0, demos.size(), demos.size());
  EXPECT_TRUE(torch::allclose(copy_x + step * copy_u, demos.x + step * demos.u, 1e-9, 1e-9));
  EXPECT_GT((copy_x - demos.x).abs().max().item<double>(), 0.01);
}

TEST(ArmTask, DartRoundsInjectTheLearnersNoise) {
  const tasks::ArmTask task(ArmMode::kVelocity);
  TempDir dir;
  const auto data = task.collect_rounds({1, 2}, 4, dir.path(), 2, nullptr);
  EXPECT_EQ(data.size(), 2 * task.steps());
  // The first round is the plain expert's, the same as collect's; the second
  // ran with the learner's noise injected, so it is not the plain expert's.
  const auto plain = task.collect(2, 4, nullptr);
  const int64_t T = task.steps();
  EXPECT_TRUE(torch::equal(data.x.narrow(0, 0, T), plain.x.narrow(0, 0, T)));
  EXPECT_FALSE(torch::equal(data.x.narrow(0, T, T), plain.x.narrow(0, T, T)));
  EXPECT_TRUE(std::filesystem::exists(dir.file("learner_round1/policy.pt")));
  EXPECT_EQ(task.rounds_for(20), (std::vector<int64_t>{5, 10, 20}));
  EXPECT_EQ(tasks::ArmTask(ArmMode::kAcceleration).round_collection(), nullptr);
}

}  // namespace
}  // namespace stablebc
