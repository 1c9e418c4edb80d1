#pragma once
/// \file
/// The overhead camera of the air-hockey table: renders each 20 Hz frame as a
/// BGR image (about the paper's cropped 385 x 203 view) with the red puck, the
/// paddle and the rims, then mild optical blur and sensor noise. Pixel
/// coordinates are continuous with pixel (c, r)'s centre at (c, r); column
/// grows from the robot's near end toward the far rim, row grows toward -x1.
#include <cstdint>
#include <random>

#include <opencv2/core.hpp>

#include "stablebc/envs/air_hockey_table.h"

namespace stablebc::envs {

struct AirHockeyCameraConfig {
  int width = 385, height = 203;
  double view_min_x = 0.35;       ///< table x0 at the image's left edge (m)
  double pixels_per_meter = 377.45;  ///< 385 px over 1.02 m: the near end to just past the far rim
  double noise_sigma = 3.0;       ///< sensor noise, grey levels per channel
  double blur_sigma = 0.8;        ///< optical blur (Gaussian, pixels)
  /// BGR colours. The puck's hue (about 174 on OpenCV's 0-180 scale) is in the
  /// tracker's 170-180 band; nothing else in the scene is saturated red.
  cv::Scalar table{232, 224, 214}, rim{70, 70, 70}, line{220, 170, 150};
  cv::Scalar paddle{110, 70, 20}, paddle_ring{200, 160, 90}, puck{60, 20, 220};
};

/// Table position (m) <-> continuous pixel coordinates (column, row).
cv::Point2d to_pixel(const AirHockeyCameraConfig& c, const Vec2& table_position);
Vec2 to_table(const AirHockeyCameraConfig& c, const cv::Point2d& pixel);

class AirHockeyCamera {
 public:
  /// Draws the sensor-noise bank from `seed`: same seed, same frames.
  AirHockeyCamera(AirHockeyCameraConfig config, const AirHockeyTableConfig& table, uint64_t seed);

  const AirHockeyCameraConfig& config() const { return c_; }
  /// A frame with the puck and paddle at these table positions.
  cv::Mat render(const Vec2& puck, const Vec2& paddle);

 private:
  AirHockeyCameraConfig c_;
  AirHockeyTableConfig table_;
  cv::Mat background_;  ///< table, rims and lines, drawn once
  cv::Mat noise_bank_;  ///< CV_16SC3, twice the frame in each direction; frames take random crops
  std::mt19937_64 rng_;
};

}  // namespace stablebc::envs
