#pragma once
/// \file
/// The paper's puck tracker, in OpenCV: threshold the frame in HSV on the
/// puck's red (hue 170-180, saturation and value 100-255), open the mask to
/// remove speckle, and take the centroid of the largest contour.
#include <optional>

#include <opencv2/core.hpp>

namespace stablebc::vision {

struct PuckTrackerConfig {
  int hue_min = 170, hue_max = 180;  ///< OpenCV's hue scale is 0-180
  int saturation_min = 100, saturation_max = 255;
  int value_min = 100, value_max = 255;
  int opening_kernel = 3;            ///< elliptical structuring element (pixels)
  double min_area = 20;              ///< smaller blobs are noise, not the puck (pixels^2)
};

/// The puck's centroid in continuous pixel coordinates (pixel (c, r)'s centre
/// at (c, r)), or nothing when no blob is large enough. Throws InputError for
/// an image that is not 8-bit BGR.
std::optional<cv::Point2d> track_puck(const cv::Mat& bgr, const PuckTrackerConfig& config = {});

}  // namespace stablebc::vision
