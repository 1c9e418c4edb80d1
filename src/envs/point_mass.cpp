#include "stablebc/envs/point_mass.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>

#include "stablebc/common/random.h"

namespace stablebc::envs {

Point sample_point(const PointMassConfig& c, std::mt19937_64& rng) {
  const double a = -c.bound + 2 * c.bound * uniform01(rng);
  const double b = -c.bound + 2 * c.bound * uniform01(rng);
  return {a, b};
}

cv::Mat goal_image(const PointMassConfig& c, const Point& goal) {
  cv::Mat image = cv::Mat::zeros(c.image_size, c.image_size, CV_8UC1);
  const int half = c.image_size / 2;
  const int row = std::clamp(static_cast<int>(std::lround(goal[0])) + half, 0, c.image_size - 1);
  const int col = std::clamp(static_cast<int>(std::lround(goal[1])) + half, 0, c.image_size - 1);
  image.at<uint8_t>(row, col) = 255;
  return image;
}

void image_pixels(const cv::Mat& image, double* out) {
  for (int r = 0; r < image.rows; ++r) {
    const uint8_t* p = image.ptr<uint8_t>(r);
    for (int k = 0; k < image.cols; ++k) out[r * image.cols + k] = p[k];
  }
}

Point clip_step(const PointMassConfig& c, const Point& u) {
  if (!std::isfinite(u[0]) || !std::isfinite(u[1])) return {0.0, 0.0};
  const double n = std::hypot(u[0], u[1]);
  if (n <= c.max_step) return u;
  return {u[0] * c.max_step / n, u[1] * c.max_step / n};
}

Point expert_action(const PointMassConfig& c, const Point& x, const Point& goal) {
  return clip_step(c, {goal[0] - x[0], goal[1] - x[1]});
}

}  // namespace stablebc::envs
