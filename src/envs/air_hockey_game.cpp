#include "stablebc/envs/air_hockey_game.h"

#include <cmath>

#include "stablebc/common/random.h"

namespace stablebc::envs {

AirHockeyGame::AirHockeyGame(AirHockeyGameConfig config, uint64_t seed)
    : c_(config), table_(c_.table), camera_(c_.camera, c_.table, seed), rng_(make_rng(seed, SeedPurpose::kGameLaunches)) {
  start(c_.demo_launch);
}

void AirHockeyGame::launch(const LaunchRange& r) {
  const double y = (2 * uniform01(rng_) - 1) * c_.launch_max_abs_y;
  const double angle = (2 * uniform01(rng_) - 1) * r.max_abs_angle_deg * M_PI / 180.0;
  const double speed = r.min_speed + uniform01(rng_) * (r.max_speed - r.min_speed);
  table_.place_puck({c_.launch_x, y}, {-speed * std::cos(angle), speed * std::sin(angle)});
  struck_ = false;
  since_progress_ = 0;
  hits_ = 0;
  observe();
  previous_ = tracked_;
}

void AirHockeyGame::start(const LaunchRange& range) {
  table_.reset({c_.launch_x, 0}, {0, 0}, c_.paddle_home);
  launch(range);
}

void AirHockeyGame::relaunch(const LaunchRange& range) { launch(range); }

void AirHockeyGame::observe() {
  frame_ = camera_.render(table_.puck(), table_.paddle());
  const auto found = vision::track_puck(frame_, c_.tracker);
  if (found) {
    tracked_ = *found;
  } else {
    ++lost_;  // keep the last position: what a robot without a fresh fix would do
  }
}

GameStep AirHockeyGame::step(const Vec2& u) {
  const auto events = table_.step(u);
  since_progress_ += 1.0 / c_.table.control_hz;
  GameStep s;
  if (events.paddle_contact) struck_ = true;
  if (struck_ && events.far_rim_contact) {
    ++hits_;
    struck_ = false;
    since_progress_ = 0;
    s.hit = true;
  }
  const auto p = table_.puck();
  if (p[0] < c_.table.near_x - c_.table.puck_radius || since_progress_ > c_.stall_seconds || !std::isfinite(p[0]))
    s.miss = true;
  previous_ = tracked_;
  observe();
  return s;
}

std::array<double, 4> AirHockeyGame::observation() const {
  return {tracked_.x, tracked_.y, previous_.x, previous_.y};
}

}  // namespace stablebc::envs
