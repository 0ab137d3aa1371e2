// BackgroundMotion and the glare mask: the camera's motion measured on the whole picture, with
// an instrument-sized region moving on its own, and nothing claimed on a featureless picture.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "media/geometry.h"
#include "tests/tracking/anchor_test_scenes.h"
#include "tracking/anchor/anchor_template.h"
#include "tracking/anchor/background_motion.h"

namespace lapar {
namespace {

const cv::Size kFrame(480, 360);

FramePyramid pyramidOf(const cv::Mat& grey, int index) {
  FramePyramid p;
  p.build(grey, index * 33333, index, PyramidParams{});
  return p;
}

// The moved point (200, 150) under h, against where it should be.
double errorAt(const cv::Matx33d& h, const cv::Matx33d& truth) {
  const cv::Point2d p(200, 150);
  return cv::norm(applyHomography(h, p) - applyHomography(truth, p));
}

class BackgroundMotionKeeping : public ::testing::TestWithParam<double> {};

// With features kept from frame to frame and with features detected afresh every frame.
TEST_P(BackgroundMotionKeeping, MeasuresTheCameraDespiteAnInstrumentMovingOnItsOwn) {
  const cv::Mat texture = test::proceduralTexture({1000, 800}, 11);
  const cv::Mat tool = test::proceduralTexture({200, 120}, 12);
  BackgroundMotionParams params;
  params.keep_fraction = GetParam();
  BackgroundMotion motion(params);
  FramePyramid previous, current;
  cv::Matx33d previous_view;
  for (int k = 0; k < 12; ++k) {
    // The camera pans and rolls; a textured bar covering a fifth of the picture moves the other way.
    const cv::Matx33d view =
        test::viewOf(kFrame, {500 + 9.0 * k, 400 - 4.0 * k}, 1.0 + 0.01 * k, 0.01 * k);
    cv::Mat image;
    cv::warpPerspective(texture, image, view, kFrame);
    tool.copyTo(image(cv::Rect(250 - 12 * k % 200, 200, 200, 120)));
    current = pyramidOf(image, k);
    if (k > 0) {
      const auto m = motion.estimate(previous, current);
      ASSERT_TRUE(m) << "frame " << k;
      EXPECT_LT(errorAt(m->h, view * previous_view.inv()), 0.5) << "frame " << k;
      EXPECT_GE(m->inlier_fraction, 0.5);
    }
    std::swap(previous, current);
    previous_view = view;
  }
}

INSTANTIATE_TEST_SUITE_P(KeptAndFresh, BackgroundMotionKeeping, ::testing::Values(0.6, 0.0));

TEST(FramePyramid, DerivativesFromACoarseLevelAreThoseOfTheWholePyramid) {
  const cv::Mat texture = test::proceduralTexture(kFrame, 14);
  FramePyramid coarse_first = pyramidOf(texture, 0), whole = pyramidOf(texture, 0);
  const std::vector<cv::Mat> from2 = coarse_first.levels(2);
  const std::vector<cv::Mat> all = whole.levels(0);
  const std::vector<cv::Mat> all_after = coarse_first.levels(0);
  ASSERT_EQ(all.size(), 2u * whole.levelCount());
  ASSERT_EQ(from2.size(), all.size() - 4);
  for (size_t i = 0; i < from2.size(); ++i)
    EXPECT_EQ(cv::norm(from2[i], all[i + 4], cv::NORM_INF), 0) << "entry " << i;
  for (size_t i = 0; i < all.size(); ++i)
    EXPECT_EQ(cv::norm(all_after[i], all[i], cv::NORM_INF), 0) << "entry " << i;
  EXPECT_EQ(all[2].data, whole.image(1).data);  // the images are shared, not copied
}

TEST(BackgroundMotion, ClaimsNothingOnAFeaturelessPicture) {
  cv::Mat flat(kFrame, CV_8U, cv::Scalar(90));
  cv::GaussianBlur(flat, flat, {0, 0}, 5);
  BackgroundMotion motion;
  EXPECT_FALSE(motion.estimate(pyramidOf(flat, 0), pyramidOf(flat, 1)));
}

TEST(BackgroundMotion, ClaimsNothingWhenThePictureDisagrees) {
  // Four quadrants moving four ways: no majority.
  const cv::Mat texture = test::proceduralTexture({480, 360}, 13);
  cv::Mat next = texture.clone();
  const cv::Point shifts[] = {{6, 0}, {-6, 0}, {0, 6}, {0, -6}};
  for (int q = 0; q < 4; ++q) {
    const cv::Rect quadrant((q % 2) * 240, (q / 2) * 180, 240, 180);
    cv::Mat moved;
    cv::warpAffine(texture, moved, cv::Matx23d(1, 0, shifts[q].x, 0, 1, shifts[q].y), kFrame,
                   cv::INTER_LINEAR, cv::BORDER_REFLECT);
    moved(quadrant).copyTo(next(quadrant));
  }
  BackgroundMotion motion;
  EXPECT_FALSE(motion.estimate(pyramidOf(texture, 0), pyramidOf(next, 1)));
}

TEST(GlareMask, MarksSaturatedPixelsAndAMargin) {
  cv::Mat grey(40, 40, CV_8U, cv::Scalar(120));
  grey.at<uchar>(20, 20) = 250;
  grey.at<uchar>(5, 5) = 234;  // bright tissue, not glare
  const cv::Mat mask = glareMask(grey, 235, 2);
  EXPECT_EQ(mask.at<uchar>(20, 20), 255);
  EXPECT_EQ(mask.at<uchar>(22, 20), 255);
  EXPECT_EQ(mask.at<uchar>(24, 20), 0);
  EXPECT_EQ(mask.at<uchar>(5, 5), 0);
  EXPECT_EQ(cv::countNonZero(glareMask(grey, 256, 2)), 0);  // the rule off
}

}  // namespace
}  // namespace lapar
