// Still images through FFmpeg: lossless PNG round trip, alpha kept, clear errors.
#include <gtest/gtest.h>

#include <fstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "media/error.h"
#include "media/ffmpeg/image_io.h"
#include "tests/support/test_support.h"

namespace lapar {
namespace {

TEST(ImageIo, PngRoundTripIsLossless) {
  const auto dir = test::scratchDir("image_io_png");
  cv::Mat bgr(37, 53, CV_8UC3);
  cv::randu(bgr, cv::Scalar::all(0), cv::Scalar::all(255));
  writePng(dir / "x.png", bgr);
  const cv::Mat back = readImage(dir / "x.png");
  ASSERT_EQ(back.size(), bgr.size());
  EXPECT_EQ(cv::norm(back, bgr, cv::NORM_INF), 0.0);
  // OpenCV reads what we wrote the same way.
  EXPECT_EQ(cv::norm(cv::imread((dir / "x.png").string()), bgr, cv::NORM_INF), 0.0);
}

TEST(ImageIo, ReadsAlphaAndJpeg) {
  const auto dir = test::scratchDir("image_io_alpha");
  cv::Mat bgra(20, 30, CV_8UC4, cv::Scalar(10, 20, 30, 128));
  cv::imwrite((dir / "a.png").string(), bgra);
  const cv::Mat rgba = readImage(dir / "a.png", PixelFormat::kRgba8);
  ASSERT_EQ(rgba.type(), CV_8UC4);
  EXPECT_EQ(rgba.at<cv::Vec4b>(5, 5), cv::Vec4b(30, 20, 10, 128));
  cv::imwrite((dir / "b.jpg").string(), cv::Mat(16, 16, CV_8UC3, cv::Scalar(200, 100, 50)));
  const cv::Mat jpeg = readImage(dir / "b.jpg");
  EXPECT_NEAR(jpeg.at<cv::Vec3b>(8, 8)[0], 200, 4);
  EXPECT_EQ(readImage(dir / "b.jpg", PixelFormat::kRgba8).at<cv::Vec4b>(8, 8)[3], 255);
}

TEST(ImageIo, ErrorsNameTheFile) {
  const auto dir = test::scratchDir("image_io_errors");
  try {
    readImage(dir / "missing.png");
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.png"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "text.png") << "not a picture";
  EXPECT_THROW(readImage(dir / "text.png"), Error);
  EXPECT_THROW(writePng(dir / "x.png", cv::Mat(4, 4, CV_8UC1)), Error);
}

}  // namespace
}  // namespace lapar
