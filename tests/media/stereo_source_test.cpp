// StereoSource: side-by-side frames split into their two views (image and I420 planes), two
// streams read in step, and clear errors for sizes that cannot pair.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "media/error.h"
#include "media/ffmpeg/image_io.h"
#include "media/stereo_source.h"
#include "tests/media/media_fixtures.h"

namespace lapar {
namespace {

// Left view shows frame i's bar code, right view i + 100.
std::filesystem::path writeSideBySide(const std::string& name, int count) {
  const auto dir = test::scratchDir(name);
  for (int i = 0; i < count; ++i) {
    cv::Mat both;
    cv::hconcat(test::patternImage(i), test::patternImage(i + 100), both);
    char file[32];
    std::snprintf(file, sizeof file, "%04d.png", i);
    writePng(dir / file, both);
  }
  return dir;
}

std::filesystem::path writeSequence(const std::string& name, int count, int first, int width) {
  const auto dir = test::scratchDir(name);
  for (int i = 0; i < count; ++i) {
    char file[32];
    std::snprintf(file, sizeof file, "%04d.png", i);
    writePng(dir / file, test::patternImage(first + i, width));
  }
  return dir;
}

TEST(StereoSource, SplitsSideBySideFramesIntoViews) {
  const auto dir = writeSideBySide("stereo_sbs", 3);
  auto stereo = StereoSource::openSideBySide(dir.string(), {.want_yuv = true});
  EXPECT_TRUE(stereo->sideBySide());
  EXPECT_EQ(stereo->width(), test::kWidth);
  EXPECT_EQ(stereo->height(), test::kHeight);
  int n = 0;
  while (auto pair = stereo->read()) {
    EXPECT_EQ(pair->left.image.cols, test::kWidth);
    EXPECT_EQ(pair->right.image.cols, test::kWidth);
    EXPECT_EQ(test::readBarcode(pair->left.image), n);
    EXPECT_EQ(test::readBarcode(pair->right.image), n + 100);
    EXPECT_EQ(test::readBarcode(pair->left.yuv.y), n);
    EXPECT_EQ(test::readBarcode(pair->right.yuv.y), n + 100);
    EXPECT_EQ(pair->right.yuv.u.cols, test::kWidth / 2);
    EXPECT_EQ(pair->left.pts_us, pair->right.pts_us);
    ++n;
  }
  EXPECT_EQ(n, 3);
}

TEST(StereoSource, ReadsTwoStreamsInStepUntilTheShorterEnds) {
  const auto left = writeSequence("stereo_left", 4, 0, test::kWidth);
  const auto right = writeSequence("stereo_right", 3, 100, test::kWidth);
  auto stereo = StereoSource::openPair(left.string(), right.string());
  EXPECT_FALSE(stereo->sideBySide());
  int n = 0;
  while (auto pair = stereo->read()) {
    EXPECT_EQ(test::readBarcode(pair->left.image), n);
    EXPECT_EQ(test::readBarcode(pair->right.image), n + 100);
    EXPECT_EQ(pair->left.index, pair->right.index);
    ++n;
  }
  EXPECT_EQ(n, 3);
}

TEST(StereoSource, StreamsOfDifferentSizesAreAnError) {
  const auto left = writeSequence("stereo_left_size", 1, 0, test::kWidth);
  const auto right = writeSequence("stereo_right_size", 1, 0, test::kWidth + 2);
  try {
    StereoSource::openPair(left.string(), right.string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("stereo streams differ in size"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("322x240"), std::string::npos) << e.what();
  }
}

TEST(StereoSource, OddWidthCannotSplit) {
  Frame frame;
  frame.image = cv::Mat(10, 33, CV_8UC3, cv::Scalar(0));
  EXPECT_THROW(splitSideBySide(frame), Error);
}

}  // namespace
}  // namespace lapar
