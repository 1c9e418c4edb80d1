#include "stablebc/envs/quadrotor_room.h"

#include <algorithm>
#include <cmath>

#include "stablebc/common/error.h"
#include "stablebc/common/random.h"
#include "stablebc/dynamics/quadrotor_model.h"

namespace stablebc::envs {

std::string to_string(FlightStatus status) {
  switch (status) {
    case FlightStatus::kFlying: return "flying";
    case FlightStatus::kReached: return "reached";
    case FlightStatus::kObstacle: return "obstacle";
    case FlightStatus::kWall: return "wall";
    case FlightStatus::kTimeout: return "timeout";
  }
  return "";
}

QuadAction clip_action(const QuadrotorRoomConfig& c, const QuadAction& u) {
  const auto lo = c.lower_bound(), hi = c.upper_bound();
  QuadAction out;
  for (int i = 0; i < 3; ++i) out[i] = std::clamp(u[i], lo[i], hi[i]);
  return out;
}

QuadState euler_step(const QuadrotorRoomConfig& c, const QuadState& x, const QuadAction& u) {
  const auto [ax, ay, az] =
      dynamics::quadrotor_acceleration(u[0], u[1], u[2], c.gravity, [](double a) { return std::tan(a); });
  return {x[0] + c.dt * x[3], x[1] + c.dt * x[4], x[2] + c.dt * x[5],
          x[3] + c.dt * ax,   x[4] + c.dt * ay,   x[5] + c.dt * az};
}

double obstacle_clearance(const QuadrotorRoomConfig& c, const double* p) {
  double nearest = INFINITY;
  for (const auto& o : c.obstacles) {
    const double dx = p[0] - o[0], dy = p[1] - o[1], dz = p[2] - o[2];
    nearest = std::min(nearest, dx * dx + dy * dy + dz * dz);
  }
  return std::sqrt(nearest) - c.obstacle_radius;
}

FlightStatus classify(const QuadrotorRoomConfig& c, const double* p, int64_t steps) {
  for (int i = 0; i < 3; ++i)
    if (!(p[i] >= 0.0 && p[i] <= c.room)) return FlightStatus::kWall;  // NaN counts as leaving
  if (obstacle_clearance(c, p) < 0.0) return FlightStatus::kObstacle;
  const double dx = p[0] - c.goal[0], dy = p[1] - c.goal[1], dz = p[2] - c.goal[2];
  if (dx * dx + dy * dy + dz * dz <= c.goal_radius * c.goal_radius) return FlightStatus::kReached;
  if (steps >= c.max_steps) return FlightStatus::kTimeout;
  return FlightStatus::kFlying;
}

void QuadrotorRoom::reset(std::mt19937_64& rng) {
  const double span = c_.start_hi - c_.start_lo;
  const double y = c_.start_lo + span * uniform01(rng);
  const double z = c_.start_lo + span * uniform01(rng);
  reset(QuadState{c_.start_x, y, z, 0.0, 0.0, 0.0});
}

void QuadrotorRoom::reset(const QuadState& x) {
  x_ = x;
  t_ = 0;
  status_ = classify(c_, x_.data(), 0);
}

FlightStatus QuadrotorRoom::step(const QuadAction& u) {
  if (done()) throw InternalError("QuadrotorRoom::step after the flight ended");
  x_ = euler_step(c_, x_, clip_action(c_, u));
  ++t_;
  status_ = classify(c_, x_.data(), t_);
  return status_;
}

}  // namespace stablebc::envs
