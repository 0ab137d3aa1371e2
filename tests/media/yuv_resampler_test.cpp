// YuvResampler: I420 planes scaled down and turned into BGR agree with OpenCV doing the same on
// the BGR picture; buffers handed out survive the next frame; bad input is refused.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "media/error.h"
#include "media/ffmpeg/yuv_resampler.h"
#include "tests/media/media_fixtures.h"

namespace lapar {
namespace {

TEST(YuvResampler, ScaledPlanesAndBgrMatchTheResizedPicture) {
  const cv::Mat picture = test::patternImage(3, 960, 540);
  const YuvPlanes planes = test::toPlanes(picture);
  YuvResampler resample;
  resample.resample(planes, {640, 360});
  ASSERT_EQ(resample.planes().y.size(), cv::Size(640, 360));
  ASSERT_EQ(resample.planes().u.size(), cv::Size(320, 180));
  cv::Mat y_expected, bgr_expected;
  cv::resize(planes.y, y_expected, {640, 360}, 0, 0, cv::INTER_AREA);
  cv::resize(picture, bgr_expected, {640, 360}, 0, 0, cv::INTER_AREA);
  EXPECT_GT(test::psnr(resample.planes().y, y_expected), 30.0);
  const cv::Mat bgr = resample.bgr();
  ASSERT_EQ(bgr.type(), CV_8UC3);
  EXPECT_GT(test::psnr(bgr, bgr_expected), 26.0);  // through 4:2:0 and two resamplings
}

TEST(YuvResampler, FullSizeSharesThePlanesAndConvertsWithTheirMatrix) {
  const cv::Mat picture = test::patternImage(5, 320, 240);
  const YuvPlanes planes = test::toPlanes(picture);  // BT.601 limited, as OpenCV makes it
  YuvResampler resample;
  resample.resample(planes, {320, 240});
  EXPECT_EQ(resample.planes().y.data, planes.y.data);
  EXPECT_GT(test::psnr(resample.bgr(), picture), 30.0);
}

TEST(YuvResampler, WhatWasHandedOutSurvivesTheNextFrame) {
  YuvResampler resample;
  resample.resample(test::toPlanes(test::patternImage(1, 640, 480)), {320, 240});
  const cv::Mat first = resample.planes().y;
  const cv::Mat copy = first.clone();
  resample.resample(test::toPlanes(test::patternImage(40, 640, 480)), {320, 240});
  EXPECT_NE(resample.planes().y.data, first.data);
  EXPECT_EQ(cv::norm(first, copy, cv::NORM_INF), 0.0);
}

TEST(YuvResampler, RefusesEmptyPlanesAndSizes) {
  YuvResampler resample;
  EXPECT_THROW(resample.resample(YuvPlanes{}, {320, 240}), Error);
  EXPECT_THROW(resample.resample(test::toPlanes(test::patternImage(1)), {0, 240}), Error);
  EXPECT_THROW(resample.bgr(), Error);
}

}  // namespace
}  // namespace lapar
