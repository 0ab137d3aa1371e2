#include "render/compositor/overlay_blend.h"

#include <gtest/gtest.h>

#include "media/error.h"
#include "render/compositor/color.h"

namespace lapar {
namespace {

YuvPlanes greyPlanes(cv::Size size, uint8_t y, uint8_t c) {
  YuvPlanes p;
  p.y = cv::Mat(size, CV_8UC1, cv::Scalar(y));
  p.u = cv::Mat(size / 2, CV_8UC1, cv::Scalar(c));
  p.v = cv::Mat(size / 2, CV_8UC1, cv::Scalar(c));
  return p;
}

// What rgbToYuvMatrix gives for one premultiplied 8-bit colour, in 8-bit plane units.
cv::Vec3f yuvOf(const cv::Vec4f& premultiplied) {
  const cv::Vec4f v = rgbToYuvMatrix(YuvMatrix::kBt709, YuvRange::kLimited) * (premultiplied / 255.0f);
  return {v[0] * 255, v[1] * 255, v[2] * 255};
}

TEST(OverlayBlend, OpaqueReplacesAndClearLeavesAlone) {
  YuvPlanes p = greyPlanes({8, 8}, 100, 128);
  cv::Mat rgba(4, 4, CV_8UC4, cv::Scalar(0, 0, 0, 0));
  rgba(cv::Rect(0, 0, 2, 2)).setTo(cv::Scalar(255, 255, 255, 255));
  blendOverlayIntoI420(rgba, {2, 4}, rgbToYuvMatrix(YuvMatrix::kBt709, YuvRange::kLimited), p);
  EXPECT_EQ(p.y.at<uint8_t>(4, 2), 235) << "limited-range white";
  EXPECT_EQ(p.y.at<uint8_t>(5, 3), 235);
  EXPECT_EQ(p.y.at<uint8_t>(4, 4), 100) << "clear overlay pixels leave the video as it was";
  EXPECT_EQ(p.y.at<uint8_t>(3, 2), 100) << "outside the patch";
  EXPECT_EQ(p.u.at<uint8_t>(2, 1), 128) << "white has neutral chroma";
}

TEST(OverlayBlend, HalfAlphaBlendsAndChromaAveragesItsBlock) {
  YuvPlanes p = greyPlanes({4, 4}, 60, 128);
  cv::Mat rgba(2, 2, CV_8UC4, cv::Scalar(0, 0, 0, 0));
  const cv::Vec4b red_half(128, 0, 0, 128);  // premultiplied: full red at alpha 0.5
  rgba.at<cv::Vec4b>(0, 0) = red_half;
  const cv::Matx44f m = rgbToYuvMatrix(YuvMatrix::kBt709, YuvRange::kLimited);
  blendOverlayIntoI420(rgba, {0, 0}, m, p);
  const cv::Vec3f over = yuvOf(cv::Vec4f(128, 0, 0, 128));
  EXPECT_NEAR(p.y.at<uint8_t>(0, 0), 60 * (1 - 128 / 255.0) + over[0], 0.51);
  EXPECT_EQ(p.y.at<uint8_t>(0, 1), 60);
  // One of the block's four texels: the mean colour is a quarter of it.
  const cv::Vec3f quarter = yuvOf(cv::Vec4f(32, 0, 0, 32));
  EXPECT_NEAR(p.v.at<uint8_t>(0, 0), 128 * (1 - 32 / 255.0) + quarter[2], 0.51);
  EXPECT_GT(p.v.at<uint8_t>(0, 0), 128) << "red raises Cr";
  EXPECT_EQ(p.v.at<uint8_t>(1, 1), 128);
}

TEST(OverlayBlend, RejectsOddOrOutsidePatches) {
  YuvPlanes p = greyPlanes({8, 8}, 0, 128);
  const cv::Matx44f m = rgbToYuvMatrix(YuvMatrix::kBt709, YuvRange::kLimited);
  const cv::Mat rgba(2, 2, CV_8UC4, cv::Scalar(0, 0, 0, 255));
  EXPECT_THROW(blendOverlayIntoI420(rgba, {1, 0}, m, p), Error);
  EXPECT_THROW(blendOverlayIntoI420(rgba, {8, 0}, m, p), Error);
  EXPECT_THROW(blendOverlayIntoI420(cv::Mat(2, 2, CV_8UC3), {0, 0}, m, p), Error);
  try {
    blendOverlayIntoI420(rgba, {7, 2}, m, p);
    ADD_FAILURE() << "an odd position must throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("2x2 at 7,2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lapar
