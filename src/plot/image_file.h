#pragma once
/// \file
/// Pictures the tasks draw with OpenCV (rollouts, contact sheets) as PNG
/// files: the one writer.
#include <string>

namespace cv {
class Mat;
}

namespace stablebc::plot {

/// Writes `image` (8-bit BGR or grey) as a PNG at `path`, atomically, making
/// its folder; InputError naming the path when encoding fails.
void write_png(const cv::Mat& image, const std::string& path);

}  // namespace stablebc::plot
