#pragma once
/// \file
/// Simulated human players for the air-hockey demonstrations: a scripted
/// teleoperator who watches the puck, predicts where it will cross their
/// hitting line (folding in reflections off the side rims), moves there and
/// strikes forward through the puck, then recovers toward home. Players differ
/// as people do: reaction delay, gain, joystick noise and dead-band, how deep
/// they strike, how early they commit and how well they aim.
#include <cstdint>
#include <deque>
#include <random>
#include <string>
#include <vector>

#include "stablebc/envs/air_hockey_table.h"

namespace stablebc::experts {

struct PlayerParams {
  int delay_frames = 1;        ///< reaction delay at 20 Hz
  double gain = 5.0;           ///< paddle speed per metre of error (1/s)
  double noise = 0.03;         ///< joystick noise, command units
  double dead_band = 0.02;     ///< commands smaller than this are zero
  double strike_x = 0.56;      ///< hitting line (paddle x0, m)
  double ready_back = 0.08;    ///< wait this far behind the line (m)
  double strike_lead = 0.28;   ///< commit to the strike this long before the puck arrives (s)
  double home_x = 0.46;        ///< recover here while the puck is away
  double align_tolerance = 0.03;  ///< strike only when this close to the puck's lane (m)
  double aim = 0.8;               ///< 0: meet the puck head on; 1: aim it at the far rim's middle
};

/// The ten players of the reproduction (D1..D10), index 0..9.
std::vector<PlayerParams> air_hockey_players();

class AirHockeyPlayer {
 public:
  AirHockeyPlayer(PlayerParams params, const envs::AirHockeyTableConfig& table, uint64_t seed);
  /// The command u (the robot's units, before its clipping) for this frame,
  /// given the paddle and where the puck truly is now.
  envs::Vec2 act(const envs::Vec2& paddle, const envs::Vec2& puck);
  /// Forget what was seen (a new rally).
  void reset() { seen_.clear(); }

 private:
  PlayerParams p_;
  envs::AirHockeyTableConfig table_;
  std::mt19937_64 rng_;
  std::deque<envs::Vec2> seen_;  ///< puck positions, newest last
};

}  // namespace stablebc::experts
