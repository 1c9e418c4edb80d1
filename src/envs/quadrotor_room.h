#pragma once
/// \file
/// The quadrotor's world of spec section 2: a 5 m cube room with seven spherical
/// obstacles and a goal. x = (p, v), u = (thrust, roll, pitch), explicit Euler
/// at 100 Hz. Plain C++ (no torch): the MPPI expert and the evaluation
/// rollouts step it millions of times.
#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace stablebc::envs {

using QuadState = std::array<double, 6>;   ///< px, py, pz, vx, vy, vz
using QuadAction = std::array<double, 3>;  ///< thrust u_T, roll u_phi, pitch u_theta

struct QuadrotorRoomConfig {
  double gravity = 9.81;       ///< a_g
  double dt = 0.01;            ///< s, explicit Euler (100 Hz)
  double thrust_margin = 1.0;  ///< thrust in [a_g - margin, a_g + margin]
  double max_angle = 0.4;      ///< |roll|, |pitch| <= 0.4 rad
  double room = 5.0;           ///< the room is [0, room]^3; leaving it is a collision
  std::array<double, 3> goal = {4.0, 2.5, 2.5};
  double goal_radius = 0.5;    ///< success within this distance of the goal
  int64_t max_steps = 1500;    ///< failure (timeout) after this many steps
  double obstacle_radius = 0.5;
  std::vector<std::array<double, 3>> obstacles = {{2, 1.5, 0.5}, {2, 3.5, 0.5}, {2, 0.5, 2.5},
                                                  {2, 2.5, 2.5}, {2, 4.5, 2.5}, {2, 1.5, 4.5},
                                                  {2, 3.5, 4.5}};
  /// Start: p = (start_x, U[start_lo, start_hi], U[start_lo, start_hi]), v = 0.
  double start_x = 0.2, start_lo = 0.5, start_hi = 4.5;

  QuadAction hover() const { return {gravity, 0.0, 0.0}; }
  QuadAction lower_bound() const { return {gravity - thrust_margin, -max_angle, -max_angle}; }
  QuadAction upper_bound() const { return {gravity + thrust_margin, max_angle, max_angle}; }
};

enum class FlightStatus { kFlying, kReached, kObstacle, kWall, kTimeout };
std::string to_string(FlightStatus status);

/// u clipped to the actuator bounds.
QuadAction clip_action(const QuadrotorRoomConfig& c, const QuadAction& u);
/// One explicit Euler step of x_dot = f(x, u) (u used as given).
QuadState euler_step(const QuadrotorRoomConfig& c, const QuadState& x, const QuadAction& u);
/// Distance from p to the nearest obstacle surface (negative inside one).
double obstacle_clearance(const QuadrotorRoomConfig& c, const double* p);
/// The status of position p after `steps` steps: collisions first, then the goal, then the clock.
FlightStatus classify(const QuadrotorRoomConfig& c, const double* p, int64_t steps);

class QuadrotorRoom {
 public:
  explicit QuadrotorRoom(QuadrotorRoomConfig config = {}) : c_(std::move(config)) {}

  const QuadrotorRoomConfig& config() const { return c_; }
  /// A start from the spec's distribution.
  void reset(std::mt19937_64& rng);
  void reset(const QuadState& x);
  /// Applies u clipped to the bounds; returns the status after the step.
  FlightStatus step(const QuadAction& u);

  const QuadState& state() const { return x_; }
  int64_t t() const { return t_; }
  FlightStatus status() const { return status_; }
  bool done() const { return status_ != FlightStatus::kFlying; }

 private:
  QuadrotorRoomConfig c_;
  QuadState x_{};
  int64_t t_ = 0;
  FlightStatus status_ = FlightStatus::kFlying;
};

}  // namespace stablebc::envs
