#pragma once
/// \file
/// One game of the paper's simplified air hockey at 20 Hz: the MuJoCo table,
/// the overhead camera and the puck tracker together, with the rules. The
/// proctor launches the puck toward the robot; a hit is a paddle contact after
/// which the puck reaches the far rim (and so comes back); a miss is the puck
/// passing the paddle into the open near end, or a rally that stalls.
#include <cstdint>
#include <random>

#include <opencv2/core.hpp>

#include "stablebc/envs/air_hockey_camera.h"
#include "stablebc/envs/air_hockey_table.h"
#include "stablebc/vision/puck_tracker.h"

namespace stablebc::envs {

/// The proctor's push: the puck starts near the far rim at a uniform lateral
/// position and moves toward the robot at a uniform angle (from straight at
/// the robot) and speed.
struct LaunchRange {
  double max_abs_angle_deg = 15;
  double min_speed = 1.0, max_speed = 1.3;  ///< m/s
};

struct AirHockeyGameConfig {
  AirHockeyTableConfig table;
  AirHockeyCameraConfig camera;
  vision::PuckTrackerConfig tracker;
  LaunchRange demo_launch{10, 0.9, 1.2};   ///< what the players are shown
  LaunchRange test_launch{20, 0.9, 1.5};   ///< wider angles, faster pucks: the covariate shift
  double launch_x = 1.15;                  ///< puck x0 at launch (m)
  double launch_max_abs_y = 0.12;          ///< lateral launch position range (m)
  Vec2 paddle_home{0.45, 0.0};            ///< where rollouts start
  double stall_seconds = 6.0;              ///< no hit for this long: the rally ends as a miss
  int max_hits = 25;                       ///< the paper's cap
};

struct GameStep {
  bool hit = false;   ///< a hit completed during this step
  bool miss = false;  ///< the rally ended (puck past the paddle, or stalled)
};

class AirHockeyGame {
 public:
  AirHockeyGame(AirHockeyGameConfig config, uint64_t seed);

  const AirHockeyGameConfig& config() const { return c_; }
  const AirHockeyTable& table() const { return table_; }
  /// A new rally: paddle at home, the puck launched from `range`.
  void start(const LaunchRange& range);
  /// After a miss: the puck relaunched, the paddle where it is.
  void relaunch(const LaunchRange& range);
  GameStep step(const Vec2& u);

  /// What the robot sees: y = (puck pixel now, puck pixel one frame ago).
  std::array<double, 4> observation() const;
  Vec2 paddle() const { return table_.paddle(); }
  const cv::Mat& frame() const { return frame_; }
  cv::Point2d tracked_pixel() const { return tracked_; }
  int hits() const { return hits_; }             // hits in the current rally
  int64_t lost_frames() const { return lost_; }  // frames where the tracker found no puck

 private:
  void launch(const LaunchRange& range);
  void observe();

  AirHockeyGameConfig c_;
  AirHockeyTable table_;
  AirHockeyCamera camera_;
  std::mt19937_64 rng_;
  cv::Mat frame_;
  cv::Point2d tracked_, previous_;
  bool struck_ = false;       ///< paddle contact since the last completed hit
  double since_progress_ = 0; ///< seconds since the launch or the last hit
  int hits_ = 0;
  int64_t lost_ = 0;
};

}  // namespace stablebc::envs
