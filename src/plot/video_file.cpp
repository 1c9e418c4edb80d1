#include "stablebc/plot/video_file.h"

#include <fmt/format.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <system_error>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"

namespace stablebc::plot {

AviFile::AviFile(const std::string& path, double fps, int width, int height)
    : path_(path), width_(width), height_(height) {
  const auto target = std::filesystem::path(path);
  if (target.extension() != ".avi") throw UsageError(path + ": a video's name must end in .avi");
  if (target.has_parent_path()) ensure_directory(target.parent_path().string());
  partial_ = (target.parent_path() / ("." + target.stem().string() + ".partial.avi")).string();
  writer_ = std::make_unique<cv::VideoWriter>(partial_, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps,
                                              cv::Size(width, height));
  if (!writer_->isOpened()) throw InputError(path + ": cannot open a video file for writing");
}

AviFile::~AviFile() {
  if (!writer_) return;
  writer_->release();
  std::error_code ignored;
  std::filesystem::remove(partial_, ignored);
}

void AviFile::write(const cv::Mat& frame) {
  if (!writer_) throw InternalError(path_ + ": frame written after commit()");
  if (frame.cols != width_ || frame.rows != height_ || frame.type() != CV_8UC3)
    throw InternalError(fmt::format("{}: a {} x {} frame of type {} in a {} x {} BGR video", path_, frame.cols,
                                    frame.rows, frame.type(), width_, height_));
  writer_->write(frame);
}

void AviFile::commit() {
  if (!writer_) return;
  writer_->release();
  std::error_code ec;
  std::filesystem::rename(partial_, path_, ec);
  writer_.reset();
  if (ec) {
    std::filesystem::remove(partial_, ec);
    throw InputError(path_ + ": cannot put the video in place: " + ec.message());
  }
}

}  // namespace stablebc::plot
