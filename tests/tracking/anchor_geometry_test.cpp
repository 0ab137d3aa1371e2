// Robust model fits and the geometry checks a model must pass before content is drawn with it.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "media/error.h"
#include "media/geometry.h"
#include "tracking/anchor/anchor_geometry.h"
#include "tracking/anchor/anchor_region.h"

namespace lapar {
namespace {

// Points spread over a 200 x 200 square, seeded, and their images under h (+ some outliers).
struct Correspondences {
  std::vector<cv::Point2f> src, dst;
  std::vector<bool> outlier;
};

Correspondences makeCorrespondences(const cv::Matx33d& h, int n, double outlier_fraction,
                                    double noise_px, uint64_t seed) {
  cv::RNG rng(seed);
  Correspondences c;
  for (int i = 0; i < n; ++i) {
    const cv::Point2d p(rng.uniform(100.0, 300.0), rng.uniform(100.0, 300.0));
    cv::Point2d q = applyHomography(h, p);
    const bool out = rng.uniform(0.0, 1.0) < outlier_fraction;
    if (out)
      q += cv::Point2d(rng.uniform(-60.0, 60.0), rng.uniform(-60.0, 60.0));
    else
      q += cv::Point2d(rng.gaussian(noise_px), rng.gaussian(noise_px));
    c.src.emplace_back(p);
    c.dst.emplace_back(q);
    c.outlier.push_back(out);
  }
  return c;
}

const cv::Matx33d kPerspective(1.05, 0.08, 12.0, -0.04, 0.97, -7.0, 2e-4, -1e-4, 1.0);
const std::vector<cv::Point2d> kQuad = boxCorners({100, 100, 200, 200});

TEST(FitModel, RecoversAHomographyDespiteThirtyPercentOutliers) {
  const Correspondences c = makeCorrespondences(kPerspective, 80, 0.3, 0.2, 1);
  const ModelFit fit = fitModel(MotionModel::kHomography, c.src, c.dst, 1.5);
  ASSERT_TRUE(fit.ok);
  EXPECT_LT(cornerShift(fit.h, kPerspective, kQuad), 0.3);
  int wrong = 0;
  for (size_t i = 0; i < c.src.size(); ++i) wrong += (fit.inliers[i] != 0) == c.outlier[i];
  EXPECT_LE(wrong, 2);  // an outlier may land within the threshold by chance
  EXPECT_LT(fit.rms_px, 0.5);
}

TEST(FitModel, SimilarityAndTranslationKeepTheirShape) {
  const cv::Matx33d sim = scaleAbout({200, 200}, 1.2, 5, -3) *
                          cv::Matx33d(std::cos(0.2), -std::sin(0.2), 0, std::sin(0.2),
                                      std::cos(0.2), 0, 0, 0, 1);
  const Correspondences cs = makeCorrespondences(sim, 40, 0.2, 0.1, 2);
  const ModelFit s = fitModel(MotionModel::kSimilarity, cs.src, cs.dst, 1.0);
  ASSERT_TRUE(s.ok);
  EXPECT_LT(cornerShift(s.h, sim, kQuad), 0.3);
  EXPECT_NEAR(s.h(2, 0), 0.0, 1e-12);
  EXPECT_NEAR(s.h(0, 0), s.h(1, 1), 1e-9);  // no shear

  const Correspondences ct = makeCorrespondences(translation(-17.5, 4.25), 30, 0.3, 0.1, 3);
  const ModelFit t = fitModel(MotionModel::kTranslation, ct.src, ct.dst, 1.0);
  ASSERT_TRUE(t.ok);
  EXPECT_NEAR(t.h(0, 2), -17.5, 0.1);
  EXPECT_NEAR(t.h(1, 2), 4.25, 0.1);
  EXPECT_EQ(t.h(0, 1), 0.0);
}

TEST(FitModel, FailsWithoutConsensusOrWithTooFewPoints) {
  cv::RNG rng(4);
  std::vector<cv::Point2f> src, dst;
  for (int i = 0; i < 40; ++i) {
    src.emplace_back(rng.uniform(0.f, 300.f), rng.uniform(0.f, 300.f));
    dst.emplace_back(rng.uniform(0.f, 300.f), rng.uniform(0.f, 300.f));
  }
  EXPECT_FALSE(fitModel(MotionModel::kHomography, src, dst, 1.0).ok);
  const Correspondences few = makeCorrespondences(kPerspective, 7, 0.0, 0.0, 5);
  EXPECT_FALSE(fitModel(MotionModel::kHomography, few.src, few.dst, 1.0).ok);
}

TEST(CheckGeometry, AcceptsPlausibleViews) {
  EXPECT_EQ(checkGeometry(cv::Matx33d::eye(), kQuad), GeometryFault::kNone);
  EXPECT_EQ(checkGeometry(kPerspective, kQuad), GeometryFault::kNone);
  EXPECT_EQ(checkGeometry(scaleAbout({200, 200}, 3.0, 100, 50), kQuad), GeometryFault::kNone);
}

TEST(CheckGeometry, NamesEachFault) {
  EXPECT_EQ(checkGeometry(cv::Matx33d(-1, 0, 400, 0, 1, 0, 0, 0, 1), kQuad),
            GeometryFault::kFlipped);
  EXPECT_EQ(checkGeometry(scaleAbout({200, 200}, 8.0, 0, 0), kQuad), GeometryFault::kAreaRatio);
  EXPECT_EQ(checkGeometry(scaleAbout({200, 200}, 0.1, 0, 0), kQuad), GeometryFault::kAreaRatio);
  EXPECT_EQ(checkGeometry(cv::Matx33d(5, 0, 0, 0, 1, 0, 0, 0, 1), kQuad),
            GeometryFault::kConditioning);
  // The horizon crosses the region: some corners in front, some behind.
  EXPECT_EQ(checkGeometry(cv::Matx33d(1, 0, 0, 0, 1, 0, -0.005, 0, 1), kQuad),
            GeometryFault::kPerspective);
  EXPECT_EQ(checkGeometry(cv::Matx33d(1, 0, 0, 0, 1, 0, 0, std::nan(""), 1), kQuad),
            GeometryFault::kNotFinite);
  // One corner pulled across the diagonal: the quadrilateral folds (a dart). A homography can
  // only do that with the horizon through the region; either way it must be refused.
  const std::vector<cv::Point2d> folded_dst = {{100, 100}, {300, 100}, {150, 150}, {100, 300}};
  std::array<cv::Point2d, 4> s, d;
  for (int i = 0; i < 4; ++i) s[i] = kQuad[i], d[i] = folded_dst[i];
  EXPECT_NE(checkGeometry(homographyFromQuads(s, d), kQuad), GeometryFault::kNone);
}

TEST(CheckGeometry, AreaChangeAndCornerShift) {
  EXPECT_NEAR(areaChange(cv::Matx33d::eye(), scaleAbout({0, 0}, 2.0, 0, 0), kQuad), 4.0, 1e-9);
  EXPECT_NEAR(cornerShift(cv::Matx33d::eye(), translation(3, 4), kQuad), 5.0, 1e-9);
}

TEST(AnchorRegion, ShapesAndTheirErrors) {
  const AnchorRegion p = pointRegion({50, 60}, 10);
  EXPECT_EQ(p.point, cv::Point2d(50, 60));
  EXPECT_NEAR(std::abs(signedArea(p.outline)), CV_PI * 100, 3.0);
  const AnchorRegion r = rectRegion({10, 20, 30, 40});
  EXPECT_NEAR(r.point.x, 24.5, 1e-9);  // pixels 10..39: centre 24.5
  EXPECT_NEAR(std::abs(signedArea(r.outline)), 1200.0, 1e-9);
  const AnchorRegion t = polygonRegion({{0, 0}, {30, 0}, {0, 30}});
  EXPECT_NEAR(t.point.x, 10.0, 1e-9);
  EXPECT_THROW(pointRegion({0, 0}, 0), UsageError);
  EXPECT_THROW(rectRegion({0, 0, 0, 5}), UsageError);
  EXPECT_THROW(polygonRegion({{0, 0}, {1, 1}}), UsageError);
  EXPECT_THROW(polygonRegion({{0, 0}, {10, 10}, {20, 20}}), UsageError);
  EXPECT_EQ(parseMotionModel("similarity"), MotionModel::kSimilarity);
  EXPECT_THROW(parseMotionModel("affine"), UsageError);
}

TEST(AnchorRegion, FractionInsideAFrame) {
  const cv::Size frame(100, 100);
  EXPECT_NEAR(fractionInside(rectRegion({20, 20, 40, 40}).outline, frame), 1.0, 1e-9);
  EXPECT_NEAR(fractionInside(rectRegion({80, 20, 40, 40}).outline, frame), 0.5, 0.05);
  EXPECT_NEAR(fractionInside(rectRegion({200, 20, 40, 40}).outline, frame), 0.0, 1e-9);
  const AnchorRegion small = pointRegion({50, 50}, 10);
  EXPECT_GE(std::min(boundingBox(grownToAtLeast(small, 96)).width,
                     boundingBox(grownToAtLeast(small, 96)).height),
            95.9);
}

}  // namespace
}  // namespace lapar
