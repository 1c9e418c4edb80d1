#pragma once
/// \file
/// A rollout's frames as an AVI file (Motion JPEG), written under a hidden
/// partial name beside the target and renamed into place by commit(): a run
/// killed halfway leaves no half video under the name asked for. The one
/// video writer of the tasks' `eval --video`.
#include <memory>
#include <string>

namespace cv {
class Mat;
class VideoWriter;
}  // namespace cv

namespace stablebc::plot {

class AviFile {
 public:
  /// UsageError naming `path` unless it ends in .avi; InputError naming it
  /// when it cannot be opened; makes its folder.
  AviFile(const std::string& path, double fps, int width, int height);
  ~AviFile();  ///< removes the partial file unless committed
  AviFile(const AviFile&) = delete;
  AviFile& operator=(const AviFile&) = delete;

  /// An 8-bit BGR frame of the size given at construction (InternalError otherwise).
  void write(const cv::Mat& frame);
  /// Closes the file and renames it into place (InputError naming the path
  /// when it cannot be, e.g. a folder of that name; the partial file goes).
  void commit();

 private:
  std::string path_, partial_;
  int width_ = 0, height_ = 0;
  std::unique_ptr<cv::VideoWriter> writer_;
};

}  // namespace stablebc::plot
