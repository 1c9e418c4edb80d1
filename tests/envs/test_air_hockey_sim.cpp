// The simulated air-hockey table, its camera and tracker, the rules and the
// scripted players (no LibTorch here).
#include <gtest/gtest.h>

#include <cmath>

#include "stablebc/common/error.h"
#include "stablebc/envs/air_hockey_camera.h"
#include "stablebc/envs/air_hockey_game.h"
#include "stablebc/envs/air_hockey_table.h"
#include "stablebc/experts/air_hockey_player.h"
#include "stablebc/vision/puck_tracker.h"

namespace stablebc {
namespace {

using envs::Vec2;

double speed(const Vec2& v) { return std::hypot(v[0], v[1]); }

TEST(AirHockeyTable, ClipsCommandsAsTheReference) {
  const envs::AirHockeyTableConfig c;
  const auto v = envs::command_velocity(c, {0.8, 0.5});
  EXPECT_DOUBLE_EQ(v[0], 1.0);
  EXPECT_DOUBLE_EQ(v[1], 0.25);
  const auto w = envs::command_velocity(c, {0.3, -0.1});
  EXPECT_DOUBLE_EQ(w[0], 0.6);
  EXPECT_DOUBLE_EQ(w[1], -0.1);
  const auto n = envs::command_velocity(c, {std::nan(""), -3.0});
  EXPECT_DOUBLE_EQ(n[0], 0.0);
  EXPECT_DOUBLE_EQ(n[1], -0.25);
}

TEST(AirHockeyTable, FarRimBounceKeepsMostOfTheEnergy) {
  envs::AirHockeyTableConfig c;
  c.control_hz = 1000;  // look at every physics step
  envs::AirHockeyTable table(c);
  const double v_in = 2.0;
  table.reset({1.2, 0.0}, {v_in, 0.0}, {0.5, 0.2});
  double max_x = 0, v_out = 0;
  bool touched = false;
  for (int k = 0; k < 400; ++k) {
    touched |= table.step({0, 0}).far_rim_contact;
    max_x = std::max(max_x, table.puck()[0]);
    if (touched && table.puck()[0] < 1.25) {
      v_out = -table.puck_velocity()[0];
      break;
    }
  }
  ASSERT_TRUE(touched);
  // Energy kept: (v_out / v_in)^2, damping on the way included.
  const double restitution = v_out / v_in;
  EXPECT_GT(restitution, 0.8);
  EXPECT_LT(restitution, 1.0);
  EXPECT_LT(max_x + c.puck_radius - c.far_x, 0.006);  // penetrates a few mm at most
  EXPECT_NEAR(table.puck()[1], 0.0, 1e-9);             // a head-on bounce stays head-on
}

TEST(AirHockeyTable, FastPuckDoesNotTunnelThroughTheRims) {
  envs::AirHockeyTable table;
  const auto& c = table.config();
  table.reset({1.0, 0.0}, {6.0, 4.0}, {0.45, 0.0});
  for (int k = 0; k < 200; ++k) {
    table.step({0, 0});
    const auto p = table.puck();
    ASSERT_TRUE(std::isfinite(p[0]) && std::isfinite(p[1]));
    ASSERT_LT(p[0], c.far_x) << "step " << k;
    if (p[0] > c.near_x) {
      ASSERT_LT(std::abs(p[1]), c.half_width) << "step " << k;
    }
    ASSERT_LT(speed(table.puck_velocity()), 7.5) << "step " << k;  // bounces never add energy
  }
}

TEST(AirHockeyTable, PaddleStrikeSendsThePuckBackWithoutExploding) {
  envs::AirHockeyTable table;
  const auto& c = table.config();
  table.reset({0.62, 0.0}, {-1.0, 0.0}, {0.45, 0.0});
  bool contact = false;
  double fastest = 0;
  for (int k = 0; k < 30; ++k) {
    contact |= table.step({0.5, 0.0}).paddle_contact;  // full speed forward
    fastest = std::max(fastest, speed(table.puck_velocity()));
  }
  EXPECT_TRUE(contact);
  // A heavy paddle at 1 m/s meeting a puck at 1 m/s: at most 3 m/s back.
  EXPECT_GT(fastest, 2.0);
  EXPECT_LT(fastest, 3.0);
  const auto q = table.paddle();
  EXPECT_LE(q[0], c.paddle_max_x + 0.005);  // the paddle stays in its workspace
}

TEST(AirHockeyTable, PaddleStaysInItsWorkspace) {
  envs::AirHockeyTable table;
  const auto& c = table.config();
  table.reset({1.3, 0.2}, {0, 0}, {0.5, 0.0});
  const Vec2 pushes[] = {{1, 1}, {-1, -1}, {1, -1}, {-1, 1}};
  for (const auto& u : pushes)
    for (int k = 0; k < 60; ++k) {
      table.step(u);
      const auto q = table.paddle();
      ASSERT_GE(q[0], c.paddle_min_x - 0.005);
      ASSERT_LE(q[0], c.paddle_max_x + 0.005);
      ASSERT_LE(std::abs(q[1]), c.paddle_max_abs_y + 0.005);
    }
}

TEST(AirHockeyCamera, PixelMappingInvertsAndPutsTheTableInView) {
  const envs::AirHockeyCameraConfig cam;
  const envs::AirHockeyTableConfig t;
  for (const Vec2 p : {Vec2{0.4, 0.1}, Vec2{1.3, -0.24}, Vec2{0.9, 0.0}}) {
    const auto back = envs::to_table(cam, envs::to_pixel(cam, p));
    EXPECT_NEAR(back[0], p[0], 1e-12);
    EXPECT_NEAR(back[1], p[1], 1e-12);
  }
  // The table's centre line is the image's middle row; x0 grows with the column.
  EXPECT_NEAR(envs::to_pixel(cam, {0.9, 0.0}).y, (cam.height - 1) / 2.0, 1e-9);
  EXPECT_LT(envs::to_pixel(cam, {0.5, 0.0}).x, envs::to_pixel(cam, {0.6, 0.0}).x);
  EXPECT_GT(envs::to_pixel(cam, {0.5, 0.1}).y, -0.5);
  const auto far_corner = envs::to_pixel(cam, {t.far_x, -t.half_width});
  EXPECT_LT(far_corner.x, cam.width - 0.5);
  EXPECT_LT(far_corner.y, cam.height - 0.5);
}

TEST(PuckTracker, FollowsThePuckWithinAPixelOverALongRally) {
  envs::AirHockeyGameConfig g;
  envs::AirHockeyGame game(g, 11);
  experts::AirHockeyPlayer player(experts::air_hockey_players()[2], g.table, 12);
  double total = 0, worst = 0;
  int64_t frames = 0;
  for (int f = 0; f < 1200; ++f) {  // one minute at 20 Hz
    const auto step = game.step(player.act(game.paddle(), game.table().puck()));
    if (step.miss) {
      game.relaunch(g.demo_launch);
      player.reset();
      continue;
    }
    const auto p = game.table().puck();
    if (p[0] < g.table.near_x + g.table.puck_radius) continue;  // leaving the picture
    const auto truth = envs::to_pixel(g.camera, p);
    const double e = std::hypot(game.tracked_pixel().x - truth.x, game.tracked_pixel().y - truth.y);
    total += e, worst = std::max(worst, e), ++frames;
  }
  ASSERT_GT(frames, 1000);
  EXPECT_LT(total / static_cast<double>(frames), 1.0);
  EXPECT_LT(worst, 3.0);
}

TEST(PuckTracker, NoPuckIsNothingAndAGreyImageIsAnError) {
  envs::AirHockeyCamera camera({}, {}, 3);
  EXPECT_FALSE(vision::track_puck(camera.render({-1.0, 0.0}, {0.5, 0.0})).has_value());
  const auto found = vision::track_puck(camera.render({0.9, 0.05}, {0.5, 0.0}));
  ASSERT_TRUE(found.has_value());
  cv::Mat grey(10, 10, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(vision::track_puck(grey), InputError);
}

TEST(AirHockeyGame, CountsAHitAndAMiss) {
  envs::AirHockeyGameConfig g;
  envs::AirHockeyGame game(g, 5);
  // Paddle out of the lane: the puck passes into the near end, a miss.
  game.start({0, 1.2, 1.2});
  bool missed = false;
  for (int k = 0; k < 60 && !missed; ++k) missed = game.step({0, 0.25}).miss;  // slide away to +y
  EXPECT_TRUE(missed);
  EXPECT_EQ(game.hits(), 0);
  // A straight strike from the puck's lane: a hit once the puck reaches the far rim.
  envs::AirHockeyGameConfig straight = g;
  straight.launch_max_abs_y = 0;
  envs::AirHockeyGame again(straight, 6);
  again.start({0, 1.0, 1.0});
  bool hit = false;
  for (int k = 0; k < 60 && !hit; ++k) {
    const double puck_x = again.table().puck()[0];
    hit = again.step({puck_x < 0.75 ? 0.5 : 0.0, 0.0}).hit;
  }
  EXPECT_TRUE(hit);
  EXPECT_EQ(again.hits(), 1);
}

TEST(AirHockeyPlayers, KeepRalliesGoing) {
  envs::AirHockeyGameConfig g;
  const auto players = experts::air_hockey_players();
  ASSERT_EQ(players.size(), 10u);
  for (size_t k : {size_t{0}, size_t{7}}) {
    envs::AirHockeyGame game(g, 20 + k);
    experts::AirHockeyPlayer player(players[k], g.table, 30 + k);
    int hits = 0, misses = 0;
    for (int f = 0; f < 1200; ++f) {
      const auto s = game.step(player.act(game.paddle(), game.table().puck()));
      hits += s.hit;
      if (s.miss) ++misses, game.relaunch(g.demo_launch), player.reset();
    }
    // A rally is about 1.5 s: a minute of play is dozens of hits, more hits than misses.
    EXPECT_GT(hits, 20) << "player " << k + 1;
    EXPECT_GT(hits, 2 * misses) << "player " << k + 1;
  }
}

}  // namespace
}  // namespace stablebc
