#include "stablebc/experts/air_hockey_player.h"

#include <algorithm>
#include <cmath>

#include "stablebc/common/normal.h"
#include "stablebc/common/random.h"

namespace stablebc::experts {
namespace {

// y after travelling freely between walls at +-limit (mirror folding).
double fold(double y, double limit) {
  const double period = 4 * limit;
  double t = std::fmod(y + limit, period);
  if (t < 0) t += period;
  return t <= 2 * limit ? t - limit : 3 * limit - t;
}

}  // namespace

std::vector<PlayerParams> air_hockey_players() {
  //        delay gain noise dead  strike ready lead  home  align aim
  return {{1, 5.0, 0.03, 0.02, 0.56, 0.08, 0.28, 0.46, 0.03, 0.8},
          {2, 6.0, 0.05, 0.03, 0.58, 0.10, 0.30, 0.47, 0.03, 0.6},
          {1, 4.0, 0.02, 0.01, 0.54, 0.07, 0.25, 0.45, 0.02, 1.0},
          {0, 7.0, 0.06, 0.04, 0.60, 0.12, 0.32, 0.48, 0.04, 0.5},
          {2, 4.5, 0.04, 0.02, 0.55, 0.08, 0.26, 0.46, 0.03, 0.9},
          {1, 8.0, 0.08, 0.05, 0.59, 0.10, 0.30, 0.47, 0.04, 0.4},
          {3, 5.5, 0.03, 0.02, 0.57, 0.09, 0.34, 0.46, 0.03, 0.7},
          {1, 3.5, 0.02, 0.00, 0.53, 0.06, 0.24, 0.44, 0.02, 1.0},
          {2, 6.5, 0.07, 0.03, 0.58, 0.11, 0.29, 0.48, 0.03, 0.6},
          {0, 5.0, 0.05, 0.06, 0.56, 0.09, 0.27, 0.45, 0.03, 0.8}};
}

AirHockeyPlayer::AirHockeyPlayer(PlayerParams params, const envs::AirHockeyTableConfig& table, uint64_t seed)
    : p_(params), table_(table), rng_(make_rng(seed, SeedPurpose::kPlayerNoise)) {}

envs::Vec2 AirHockeyPlayer::act(const envs::Vec2& paddle, const envs::Vec2& puck) {
  seen_.push_back(puck);
  while (static_cast<int>(seen_.size()) > p_.delay_frames + 2) seen_.pop_front();
  const size_t n = seen_.size();
  const size_t now = n >= static_cast<size_t>(p_.delay_frames) + 1 ? n - 1 - p_.delay_frames : 0;
  const envs::Vec2 pos = seen_[now];
  const envs::Vec2 prev = now > 0 ? seen_[now - 1] : pos;
  const double hz = table_.control_hz;
  const double vx = (pos[0] - prev[0]) * hz, vy = (pos[1] - prev[1]) * hz;
  // The delayed view, extrapolated to now as a person anticipates.
  const double lag = p_.delay_frames / hz;
  const double x_now = pos[0] + vx * lag;
  const double lane = table_.half_width - table_.puck_radius;
  envs::Vec2 target{p_.home_x, 0.5 * pos[1]};
  const double reach = table_.paddle_max_x + table_.paddle_radius + table_.puck_radius;
  if (vx < -0.05) {
    const double t_cross = std::max(0.0, (x_now - p_.strike_x) / -vx);
    const double y_cross = fold(pos[1] + vy * (lag + t_cross), lane);
    // Strike through the puck's centre toward the far rim.
    // Aim: meet the puck so that the contact normal points at the middle of
    // the far rim (the puck leaves along it); `aim` is how well a player does it.
    const double dx = table_.far_x - p_.strike_x, dy = -y_cross, norm = std::hypot(dx, dy);
    const double y_meet = y_cross - p_.aim * (dy / norm) * (table_.paddle_radius + table_.puck_radius);
    // Commit forward only when lined up; otherwise keep sliding across.
    const bool lined_up = std::abs(paddle[1] - y_meet) < p_.align_tolerance;
    target = t_cross > p_.strike_lead || !lined_up ? envs::Vec2{p_.strike_x - p_.ready_back, y_meet}
                                                   : envs::Vec2{p_.strike_x + 0.15, y_meet};
  } else if (std::abs(vx) <= 0.05 && pos[0] < reach) {
    target = {pos[0] + 0.15, pos[1]};  // a slow puck within reach: push it away
  }
  envs::Vec2 u{p_.gain * (target[0] - paddle[0]) / table_.command_x_scale, p_.gain * (target[1] - paddle[1])};
  for (double* v : {&u.x, &u.y}) {
    *v += p_.noise * standard_normal(rng_);
    if (std::abs(*v) < p_.dead_band) *v = 0;
  }
  u[0] = std::clamp(u[0], -table_.command_x_limit / table_.command_x_scale,
                    table_.command_x_limit / table_.command_x_scale);
  u[1] = std::clamp(u[1], -table_.command_y_limit, table_.command_y_limit);
  return u;
}

}  // namespace stablebc::experts
