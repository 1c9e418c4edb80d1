#pragma once
/// \file
/// The visual point mass of spec section 3: x(t+1) = x(t) + u with ||u|| <= 1,
/// start and goal uniform in [-10, 10]^2, and the goal seen only as a 21x21
/// image that is black except the pixel round(goal) + 10 (row = first
/// coordinate), set to 255. The image is an OpenCV matrix; the dataset and the
/// policy see its 441 pixels in row-major order.
#include <opencv2/core/mat.hpp>

#include <array>
#include <cstdint>
#include <random>

namespace stablebc::envs {

struct PointMassConfig {
  double bound = 10.0;    ///< start and goal uniform in [-bound, bound]^2
  int image_size = 21;    ///< 2 * bound + 1 pixels per side
  double max_step = 1.0;  ///< ||u|| <= max_step
  int64_t steps = 30;     ///< steps per evaluation rollout
};

using Point = std::array<double, 2>;

Point sample_point(const PointMassConfig& c, std::mt19937_64& rng);
/// The goal image, CV_8UC1, image_size x image_size.
cv::Mat goal_image(const PointMassConfig& c, const Point& goal);
/// The image's pixels, row-major, as doubles 0..255, into out[0 .. size^2).
void image_pixels(const cv::Mat& image, double* out);
/// The expert: u = goal - x, rescaled to norm max_step when longer.
Point expert_action(const PointMassConfig& c, const Point& x, const Point& goal);
/// u clipped to norm max_step (NaN counts as no move).
Point clip_step(const PointMassConfig& c, const Point& u);

}  // namespace stablebc::envs
