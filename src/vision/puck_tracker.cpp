#include "stablebc/vision/puck_tracker.h"

#include <opencv2/imgproc.hpp>
#include <vector>

#include "stablebc/common/error.h"

namespace stablebc::vision {

std::optional<cv::Point2d> track_puck(const cv::Mat& bgr, const PuckTrackerConfig& c) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw InputError("puck tracker: expected an 8-bit BGR image");
  cv::Mat hsv, mask;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  cv::inRange(hsv, cv::Scalar(c.hue_min, c.saturation_min, c.value_min),
              cv::Scalar(c.hue_max, c.saturation_max, c.value_max), mask);
  if (c.opening_kernel > 1) {
    const auto kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(c.opening_kernel, c.opening_kernel));
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, kernel);
  }
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  const std::vector<cv::Point>* best = nullptr;
  double best_area = 0;
  for (const auto& contour : contours) {
    const double area = cv::contourArea(contour);
    if (area > best_area) best_area = area, best = &contour;
  }
  if (!best || best_area < c.min_area) return std::nullopt;
  // The centroid of the blob's pixels inside the largest contour.
  cv::Mat blob = cv::Mat::zeros(mask.size(), CV_8UC1);
  cv::drawContours(blob, std::vector<std::vector<cv::Point>>{*best}, 0, cv::Scalar(255), cv::FILLED);
  cv::bitwise_and(blob, mask, blob);
  const cv::Moments m = cv::moments(blob, true);
  if (m.m00 <= 0) return std::nullopt;
  return cv::Point2d(m.m10 / m.m00, m.m01 / m.m00);
}

}  // namespace stablebc::vision
