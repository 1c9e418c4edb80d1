#pragma once
/// \file
/// The air-hockey table of spec section 4, simulated by MuJoCo: a table with
/// rims on three sides (the near end, behind the robot's paddle, is open), a
/// puck on planar slide joints with light damping (the air cushion: no contact
/// with the surface), and a velocity-controlled paddle. Coordinates are the
/// robot's: x0 (m) points from the robot to the far rim, x1 (m) across.
///
/// Facts from the public Robot Air Hockey Challenge model: puck radius
/// 0.03165 m, mass 0.01 kg, joint damping 0.005, timestep 1 ms. The table is
/// smaller (the paper's game: hit against the far rim, the puck comes back).
/// Collision shapes are spheres centred in the plane of motion, which for
/// planar motion is exactly the contact of two discs / a disc and a wall.
#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "stablebc/envs/vec2.h"

namespace stablebc::envs {

struct AirHockeyTableConfig {
  double near_x = 0.35;       ///< the open near end: a puck past it is a miss
  double far_x = 1.35;        ///< inner face of the far rim
  double half_width = 0.25;   ///< inner faces of the side rims at x1 = +-half_width
  double puck_radius = 0.03165;
  double puck_mass = 0.01;
  double puck_damping = 0.005;
  double paddle_radius = 0.04;
  /// The paddle's workspace (its centre), near the robot.
  double paddle_min_x = 0.42, paddle_max_x = 0.70;
  double paddle_max_abs_y = 0.21;
  double timestep = 0.001;    ///< physics step (s)
  double control_hz = 20.0;   ///< observation and control rate
  /// Rim and paddle contacts: MuJoCo solref (time constant, damping ratio) and
  /// solimp. Lightly damped so a bounce keeps most of the energy; stiffer
  /// (shorter time constants, lower damping) gains energy at a 1 ms step.
  double contact_timeconst = 0.02, contact_dampratio = 0.05;
  /// The reference's command clipping: x doubled then [-1, 1], y [-0.25, 0.25] (m/s).
  double command_x_scale = 2.0, command_x_limit = 1.0, command_y_limit = 0.25;

  int substeps() const;  ///< physics steps per control period
};

/// Paddle velocity (m/s) that a command u produces: the reference's clipping.
Vec2 command_velocity(const AirHockeyTableConfig& c, const Vec2& u);

/// What happened during one control period.
struct TableEvents {
  bool paddle_contact = false;    ///< the puck touched the paddle
  bool far_rim_contact = false;   ///< the puck touched the far rim
  bool side_rim_contact = false;
};

class AirHockeyTable {
 public:
  explicit AirHockeyTable(AirHockeyTableConfig config = {});
  ~AirHockeyTable();
  AirHockeyTable(const AirHockeyTable&) = delete;
  AirHockeyTable& operator=(const AirHockeyTable&) = delete;

  const AirHockeyTableConfig& config() const { return c_; }
  /// The MJCF text the table is built from.
  static std::string mjcf(const AirHockeyTableConfig& c);

  /// Places puck and paddle (paddle at rest, clamped into its workspace).
  void reset(const Vec2& puck, const Vec2& puck_velocity, const Vec2& paddle);
  /// Moves the puck only (the proctor's push after a miss); the paddle stays.
  void place_puck(const Vec2& puck, const Vec2& puck_velocity);
  /// One control period with command u (clipped by command_velocity); the
  /// paddle does not leave its workspace.
  TableEvents step(const Vec2& u);

  Vec2 puck() const;
  Vec2 puck_velocity() const;
  Vec2 paddle() const;

 private:
  struct Mj;
  AirHockeyTableConfig c_;
  std::unique_ptr<Mj> mj_;
};

}  // namespace stablebc::envs
