// Content pinned to an anchor: it follows the homography, fades out within 200 ms of the
// anchor being lost (where it was last seen), on the lesson clock, and is back at once when the
// anchor is verified again.
#include <gtest/gtest.h>

#include "lesson/draw/anchor_debug_layer.h"
#include "lesson/player/anchored_overlay.h"
#include "tracking/anchor/anchor_geometry.h"

namespace lapar {
namespace {

const std::array<cv::Point2d, 4> kCorners = {cv::Point2d(100, 100), cv::Point2d(200, 100),
                                             cv::Point2d(200, 150), cv::Point2d(100, 150)};

AnchorState stateWith(AnchorStatus status, const cv::Matx33d& h) {
  AnchorState s;
  s.id = "a";
  s.status = status;
  s.reference_to_frame = h;
  s.confidence = hasPose(status) ? 0.9 : 0.0;
  return s;
}

ImageSource picture() {
  ImageSource image;
  image.key = "test";
  image.rgba = cv::Mat(10, 20, CV_8UC4, cv::Scalar(255, 0, 0, 255));
  return image;
}

constexpr int64_t kFrameUs = 33333;

TEST(AnchoredOverlay, FollowsTheHomography) {
  AnchoredOverlay overlay(kCorners, 0.2);
  const cv::Matx33d h = scaleAbout({0, 0}, 2.0, 10, -5);
  std::optional<QuadItem> quad;
  for (int k = 0; k < 10; ++k)
    quad = overlay.update(stateWith(AnchorStatus::kTracking, h), k * kFrameUs, picture());
  ASSERT_TRUE(quad);
  EXPECT_FLOAT_EQ(quad->opacity, 1.0f);
  EXPECT_NEAR(quad->corners[0].x, 210, 1e-4);
  EXPECT_NEAR(quad->corners[0].y, 195, 1e-4);
  EXPECT_NEAR(quad->corners[2].x, 410, 1e-4);
  EXPECT_NEAR(quad->corners[2].y, 295, 1e-4);
  EXPECT_EQ(quad->image.key, "test");
}

TEST(AnchoredOverlay, FadesOutWithin200msWhereItWasLastSeenAndIsBackAtOnce) {
  AnchoredOverlay overlay(kCorners, 0.2);
  const cv::Matx33d seen = translation(30, 0), elsewhere = translation(-300, 0);
  int64_t t = 0;
  for (; t < 300000; t += kFrameUs)
    overlay.update(stateWith(AnchorStatus::kTracking, seen), t, picture());
  ASSERT_DOUBLE_EQ(overlay.opacity(), 1.0);
  const int64_t lost_at = t;
  double previous = 1.0;
  for (; t < lost_at + 200000; t += kFrameUs) {
    // A lost state may carry a stale or wrong model: the overlay must not use it.
    auto quad = overlay.update(stateWith(AnchorStatus::kLost, elsewhere), t, picture());
    EXPECT_LT(overlay.opacity(), previous);
    previous = overlay.opacity();
    if (quad) {
      EXPECT_NEAR(quad->corners[0].x, 130, 1e-4);
    }
  }
  EXPECT_FALSE(overlay.update(stateWith(AnchorStatus::kLost, elsewhere), lost_at + 200000,
                              picture()));
  EXPECT_DOUBLE_EQ(overlay.opacity(), 0.0);
  for (t = lost_at + 200000; t < lost_at + 1000000; t += kFrameUs)
    EXPECT_FALSE(overlay.update(stateWith(AnchorStatus::kLost, elsewhere), t, picture()));
  // Re-acquired somewhere new: shown at once, at the new place.
  auto quad = overlay.update(stateWith(AnchorStatus::kReacquired, elsewhere), t, picture());
  ASSERT_TRUE(quad);
  EXPECT_NEAR(quad->corners[0].x, -200, 1e-4);
  EXPECT_FLOAT_EQ(quad->opacity, 1.0f);
}

TEST(AnchoredOverlay, ShownFromTheFirstFrameItsAnchorIsTracked) {
  AnchoredOverlay overlay(kCorners, 0.2);
  auto quad = overlay.update(stateWith(AnchorStatus::kTracking, cv::Matx33d::eye()), 0, picture());
  ASSERT_TRUE(quad);
  EXPECT_FLOAT_EQ(quad->opacity, 1.0f);
}

TEST(AnchoredOverlay, NothingBeforeTheAnchorIsEverFound) {
  AnchoredOverlay overlay(kCorners);
  for (int k = 0; k < 20; ++k)
    EXPECT_FALSE(overlay.update(stateWith(AnchorStatus::kAcquiring, cv::Matx33d::eye()),
                                k * kFrameUs, picture()));
}

TEST(AnchoredOverlay, ASeekBackRestartsTheRamp) {
  AnchoredOverlay overlay(kCorners, 0.2);
  for (int k = 0; k < 20; ++k)
    overlay.update(stateWith(AnchorStatus::kTracking, cv::Matx33d::eye()), k * kFrameUs,
                   picture());
  EXPECT_DOUBLE_EQ(overlay.opacity(), 1.0);
  // Back to a time when the anchor was lost: no fade-out carried over from the later time.
  EXPECT_FALSE(overlay.update(stateWith(AnchorStatus::kLost, cv::Matx33d::eye()), 0, picture()));
  EXPECT_DOUBLE_EQ(overlay.opacity(), 0.0);
}

TEST(AnchoredOverlay, FadeStepIsLinearOnTheClock) {
  EXPECT_DOUBLE_EQ(fadeStep(0.0, true, 0.1, 0.2), 0.5);
  EXPECT_DOUBLE_EQ(fadeStep(0.5, false, 0.05, 0.2), 0.25);
  EXPECT_DOUBLE_EQ(fadeStep(0.9, true, 1.0, 0.2), 1.0);
  EXPECT_DOUBLE_EQ(fadeStep(0.1, false, 1.0, 0.2), 0.0);
  EXPECT_DOUBLE_EQ(anchorOpacityStep(0.0, true, 0.01, 0.2), 1.0);
  EXPECT_DOUBLE_EQ(anchorOpacityStep(1.0, false, 0.05, 0.2), 0.75);
}

TEST(AnchoredOverlay, RefusesQuadsBehindTheHorizon) {
  EXPECT_TRUE(mapQuad(cv::Matx33d::eye(), kCorners));
  EXPECT_FALSE(mapQuad(cv::Matx33d(1, 0, 0, 0, 1, 0, -0.008, 0, 1), kCorners));
}

TEST(AnchorDebugLayer, RegionFeaturesAndLabel) {
  AnchorDebug debug;
  debug.id = "a";
  debug.region = {{10, 10}, {50, 10}, {50, 40}};
  debug.features = {{20, 20}, {30, 25}, {40, 30}};
  debug.inlier = {1, 0, 1};
  const auto items = anchorDebugItems(debug, stateWith(AnchorStatus::kTracking, {}), 1.0f);
  ASSERT_EQ(items.size(), 5u);  // outline, three markers, label
  const auto& outline = std::get<PolylineItem>(items[0]);
  EXPECT_TRUE(outline.closed);
  EXPECT_EQ(outline.points.size(), 3u);
  EXPECT_FLOAT_EQ(outline.color.g, anchorStatusColor(AnchorStatus::kTracking).g);
  const auto& inlier = std::get<PolylineItem>(items[1]);
  const auto& outlier = std::get<PolylineItem>(items[2]);
  EXPECT_NE(inlier.color.r, outlier.color.r);
  const auto& label = std::get<TextItem>(items[4]);
  EXPECT_EQ(label.utf8, "a tracking 0.90");
  // Lost: no outline or features, just the label in its slot.
  const auto lost = anchorDebugItems(AnchorDebug{"a", {}, {}, {}},
                                     stateWith(AnchorStatus::kLost, {}), 1.0f, 2);
  ASSERT_EQ(lost.size(), 1u);
  EXPECT_GT(std::get<TextItem>(lost[0]).position.y, 40.0f);
}

}  // namespace
}  // namespace lapar
