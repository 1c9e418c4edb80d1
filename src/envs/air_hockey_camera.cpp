#include "stablebc/envs/air_hockey_camera.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "stablebc/common/error.h"
#include "stablebc/common/normal.h"
#include "stablebc/common/random.h"

namespace stablebc::envs {
namespace {

constexpr int kShift = 4;  // fixed-point bits for sub-pixel drawing
constexpr double kScale = 1 << kShift;

cv::Point fixed_point(const cv::Point2d& p) {
  return {static_cast<int>(std::lround(p.x * kScale)), static_cast<int>(std::lround(p.y * kScale))};
}

void disc(cv::Mat& img, const cv::Point2d& centre, double radius_px, const cv::Scalar& colour) {
  cv::circle(img, fixed_point(centre), static_cast<int>(std::lround(radius_px * kScale)), colour, cv::FILLED,
             cv::LINE_AA, kShift);
}

}  // namespace

cv::Point2d to_pixel(const AirHockeyCameraConfig& c, const Vec2& p) {
  const double half_height_m = c.height / (2.0 * c.pixels_per_meter);
  return {(p[0] - c.view_min_x) * c.pixels_per_meter - 0.5, (half_height_m - p[1]) * c.pixels_per_meter - 0.5};
}

Vec2 to_table(const AirHockeyCameraConfig& c, const cv::Point2d& px) {
  const double half_height_m = c.height / (2.0 * c.pixels_per_meter);
  return {(px.x + 0.5) / c.pixels_per_meter + c.view_min_x, half_height_m - (px.y + 0.5) / c.pixels_per_meter};
}

AirHockeyCamera::AirHockeyCamera(AirHockeyCameraConfig config, const AirHockeyTableConfig& table, uint64_t seed)
    : c_(config), table_(table), rng_(make_rng(seed, SeedPurpose::kCameraNoise)) {
  if (c_.width < 16 || c_.height < 16 || !(c_.pixels_per_meter > 0) || !(c_.noise_sigma >= 0))
    throw InputError("air hockey camera: image size, scale and noise must be positive");
  background_ = cv::Mat(c_.height, c_.width, CV_8UC3, c_.rim);
  const auto top_left = to_pixel(c_, {table_.near_x - 1.0, table_.half_width});
  const auto bottom_right = to_pixel(c_, {table_.far_x, -table_.half_width});
  cv::rectangle(background_, fixed_point(top_left), fixed_point(bottom_right), c_.table, cv::FILLED, cv::LINE_AA,
                kShift);
  const double mid = 0.5 * (table_.near_x + table_.far_x);
  cv::line(background_, fixed_point(to_pixel(c_, {mid, table_.half_width})),
           fixed_point(to_pixel(c_, {mid, -table_.half_width})), c_.line, 2, cv::LINE_AA, kShift);
  // The noise bank: Box-Muller draws from the seeded generator.
  noise_bank_ = cv::Mat(2 * c_.height, 2 * c_.width, CV_16SC3);
  auto* n = noise_bank_.ptr<int16_t>();
  const size_t count = noise_bank_.total() * 3;
  for (size_t i = 0; i < count; ++i)
    n[i] = static_cast<int16_t>(std::lround(c_.noise_sigma * standard_normal(rng_)));
}

cv::Mat AirHockeyCamera::render(const Vec2& puck, const Vec2& paddle) {
  cv::Mat frame = background_.clone();
  const double s = c_.pixels_per_meter;
  disc(frame, to_pixel(c_, paddle), table_.paddle_radius * s, c_.paddle);
  disc(frame, to_pixel(c_, paddle), 0.5 * table_.paddle_radius * s, c_.paddle_ring);
  disc(frame, to_pixel(c_, puck), table_.puck_radius * s, c_.puck);
  cv::Mat blurred;
  cv::GaussianBlur(frame, blurred, cv::Size(5, 5), c_.blur_sigma);
  if (c_.noise_sigma <= 0) return blurred;
  const int dx = static_cast<int>(uniform_below(rng_, static_cast<uint64_t>(c_.width)));
  const int dy = static_cast<int>(uniform_below(rng_, static_cast<uint64_t>(c_.height)));
  cv::Mat noisy;
  cv::add(blurred, noise_bank_(cv::Rect(dx, dy, c_.width, c_.height)), noisy, cv::noArray(), CV_8UC3);
  return noisy;
}

}  // namespace stablebc::envs
