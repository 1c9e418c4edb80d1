// The one AVI writer: a video appears under its name only when committed.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/core.hpp>

#include "stablebc/common/error.h"
#include "stablebc/plot/video_file.h"
#include "tests/support/test_support.h"

namespace stablebc {
namespace {

using stablebc::testing::TempDir;

TEST(AviFile, AppearsUnderItsNameOnlyWhenCommitted) {
  TempDir dir;
  const auto path = dir.file("sub/roll.avi"), partial = dir.file("sub/.roll.partial.avi");
  {
    plot::AviFile video(path, 20, 64, 48);
    for (int k = 0; k < 5; ++k) video.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(10 * k, 50, 200)));
    EXPECT_TRUE(std::filesystem::exists(partial));
    EXPECT_FALSE(std::filesystem::exists(path));
    video.commit();
  }
  EXPECT_GT(std::filesystem::file_size(path), 500u);
  EXPECT_FALSE(std::filesystem::exists(partial));
  {
    // Abandoned (an exception unwinding past it): the partial file goes, the
    // committed one stays as it was. (A kill leaves the hidden partial file, never a half video under the name.)
    const auto before = std::filesystem::file_size(path);
    plot::AviFile again(path, 20, 64, 48);
    again.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(0, 0, 0)));
    EXPECT_EQ(std::filesystem::file_size(path), before);
  }
  EXPECT_FALSE(std::filesystem::exists(partial));
  // A folder where the video should go: an error naming it, and no partial file left.
  std::filesystem::create_directories(dir.file("taken.avi/inside"));
  plot::AviFile blocked(dir.file("taken.avi"), 20, 64, 48);
  blocked.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(0, 0, 0)));
  EXPECT_THROW_WITH(blocked.commit(), InputError, "taken.avi");
  EXPECT_FALSE(std::filesystem::exists(dir.file(".taken.partial.avi")));
}

TEST(AviFile, RefusesOtherNamesAndFramesOfAnotherSize) {
  TempDir dir;
  EXPECT_THROW_WITH(plot::AviFile(dir.file("roll.mp4"), 20, 64, 48), UsageError, ".avi", "roll.mp4");
  plot::AviFile video(dir.file("roll.avi"), 20, 64, 48);
  EXPECT_THROW_WITH(video.write(cv::Mat(40, 64, CV_8UC3)), InternalError, "64 x 40");
  EXPECT_THROW_WITH(video.write(cv::Mat(48, 64, CV_8UC1)), InternalError, "64 x 48");
}

}  // namespace
}  // namespace stablebc
