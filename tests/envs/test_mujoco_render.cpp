// MuJoCo's own renderer, headless through EGL: it draws the simulated state
// where it is, the markers it is given, and a light sky where nothing is.
#include <gtest/gtest.h>

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cstddef>
#include <opencv2/core.hpp>

#include "stablebc/common/error.h"
#include "stablebc/envs/arm.h"
#include "stablebc/envs/mujoco_render.h"
#include "stablebc/experts/arm_expert.h"
#include "tests/support/test_support.h"

namespace stablebc {
namespace {

// Pixels of a strongly coloured hue: red (the obstacle) or green (the goal marker).
int count_hue(const cv::Mat& bgr, int channel) {
  int n = 0;
  for (int r = 0; r < bgr.rows; ++r)
    for (int c = 0; c < bgr.cols; ++c) {
      const auto& p = bgr.at<cv::Vec3b>(r, c);
      const int other = channel == 2 ? std::max(p[0], p[1]) : std::max(p[0], p[2]);
      n += p[channel] > 120 && p[channel] > other + 60;
    }
  return n;
}

envs::RenderCamera side_view() {
  envs::RenderCamera cam;
  cam.lookat = {0.3, 0, 0.35};
  cam.distance = 1.4;
  cam.azimuth = -90;  // from the robot's left (+y), looking along -y
  cam.elevation = -10;
  return cam;
}

TEST(MujocoRender, DrawsTheArmTheObstacleAndTheMarkersWhereTheyAre) {
  envs::ArmSim sim;
  const auto q = experts::arm_ready_posture();
  sim.reset(q, {0.55, 0, 0.3}, {0.45, 0, 0.25});
  envs::MujocoRenderer renderer(sim.mj_model(), 160, 120);
  ASSERT_EQ(renderer.width(), 160);
  const cv::Mat seen = renderer.render(sim.mj_data(), side_view());
  ASSERT_EQ(seen.rows, 120);
  ASSERT_EQ(seen.cols, 160);
  ASSERT_EQ(seen.type(), CV_8UC3);
  EXPECT_GT(count_hue(seen, 2), 50);    // the red obstacle, in front of the camera
  EXPECT_EQ(count_hue(seen, 1), 0);     // no goal marker asked for
  // Rows top to bottom: the top left corner is sky (nothing drawn there, its
  // colour exact), the bottom left floor.
  EXPECT_EQ(seen.at<cv::Vec3b>(2, 2), cv::Vec3b(245, 240, 235));
  EXPECT_NE(seen.at<cv::Vec3b>(117, 2), cv::Vec3b(245, 240, 235));

  envs::RenderMarker goal;
  goal.from = sim.goal();
  goal.radius = 0.03;
  goal.rgba = {0.1F, 0.8F, 0.2F, 1.0F};
  EXPECT_GT(count_hue(renderer.render(sim.mj_data(), side_view(), {goal}), 1), 5);

  // The obstacle moved behind the camera leaves no red; the arm moved changes the picture.
  sim.reset(q, {0.55, 0, 0.3}, {0.3, 3.0, 0.3});
  const cv::Mat away = renderer.render(sim.mj_data(), side_view());
  EXPECT_EQ(count_hue(away, 2), 0);
  auto bent = q;
  bent[1] += 0.6;
  sim.reset(bent, {0.55, 0, 0.3}, {0.3, 3.0, 0.3});
  const cv::Mat moved = renderer.render(sim.mj_data(), side_view());
  EXPECT_GT(cv::norm(moved, away, cv::NORM_L1), 1000.0);
  // The same state, the same picture.
  EXPECT_EQ(cv::norm(renderer.render(sim.mj_data(), side_view()), moved, cv::NORM_L1), 0.0);
}

TEST(MujocoRender, MujocosFatalErrorsAreThrownNotAwaitingEnter) {
  envs::ArmSim sim;  // its loader routes MuJoCo's errors
  // An allocation MuJoCo cannot make: mju_error from inside MuJoCo's C code.
  EXPECT_THROW_WITH(mju_malloc(size_t{1} << 62), Error, "MuJoCo: ");
}

TEST(MujocoRender, RefusesFrameSizesOutsideItsRange) {
  envs::ArmSim sim;
  EXPECT_THROW_WITH(envs::MujocoRenderer(sim.mj_model(), 8, 120), InputError, "8 x 120");
  EXPECT_THROW_WITH(envs::MujocoRenderer(sim.mj_model(), 160, 5000), InputError, "160 x 5000");
}

}  // namespace
}  // namespace stablebc
