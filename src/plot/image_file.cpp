#include "stablebc/plot/image_file.h"

#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"

namespace stablebc::plot {

void write_png(const cv::Mat& image, const std::string& path) {
  std::vector<uint8_t> png;
  if (!cv::imencode(".png", image, png)) throw InputError(path + ": PNG encoding failed");
  const auto parent = std::filesystem::path(path).parent_path().string();
  if (!parent.empty()) ensure_directory(parent);
  write_text_atomically(path, std::string(png.begin(), png.end()));
}

}  // namespace stablebc::plot
