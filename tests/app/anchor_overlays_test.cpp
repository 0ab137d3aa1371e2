// AnchorOverlays, the anchor part of `lapar render`: the attached overlay follows the plate,
// the debug layer appears on request, and option mistakes are usage errors.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "app/cli/anchor_overlays.h"
#include "media/error.h"
#include "tests/support/test_support.h"

namespace lapar {
namespace {

// A seeded texture panned by `shift` pixels, as a render frame (Y plane only).
Frame pannedFrame(const cv::Mat& texture, double shift, int64_t index) {
  Frame f;
  cv::warpAffine(texture, f.yuv.y, cv::Matx23d(1, 0, -100 + shift, 0, 1, -80), cv::Size(480, 270));
  f.index = index;
  f.pts_us = index * 40000;
  return f;
}

cv::Mat texture() {
  cv::Mat t(500, 700, CV_8UC1);
  cv::RNG(5).fill(t, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(t, t, cv::Size(), 2.0);
  cv::normalize(t, t, 0, 255, cv::NORM_MINMAX);
  return t;
}

TEST(AnchorOverlays, AttachedOverlayFollowsTheAnchor) {
  const auto dir = test::scratchDir("AnchorOverlays");
  const std::string overlay = (dir / "card.png").string();
  ASSERT_TRUE(cv::imwrite(overlay, cv::Mat(40, 80, CV_8UC3, cv::Scalar(0, 200, 255))));
  AnchorOverlayOptions options;
  options.anchors = {"240,135,50"};
  options.attach = true;
  options.debug = true;
  AnchorOverlays overlays(options, overlay, "", {480, 270});
  ASSERT_TRUE(overlays.enabled());
  ASSERT_TRUE(overlays.attached());
  const cv::Mat t = texture();
  std::optional<cv::Point2f> first_corner;
  for (int k = 0; k < 12; ++k) {
    const DrawList list = overlays.items(pannedFrame(t, -3.0 * k, k));
    EXPECT_EQ(list.pts_us, k * 40000);
    ASSERT_EQ(overlays.states().size(), 1u);
    EXPECT_TRUE(hasPose(overlays.states()[0].status)) << "frame " << k;
    const QuadItem* quad = nullptr;
    int polylines = 0;
    for (const auto& item : list.items) {
      if (auto* q = std::get_if<QuadItem>(&item)) quad = q;
      polylines += std::holds_alternative<PolylineItem>(item);
    }
    EXPECT_GT(polylines, 2);  // border, region, feature markers
    ASSERT_NE(quad, nullptr) << "frame " << k;  // from the first frame: tracked from it
    if (!first_corner) first_corner = quad->corners[0] + cv::Point2f(3.0f * k, 0);
    // 30 % of the frame's width, centred on the anchor, moving with the picture.
    EXPECT_NEAR(quad->corners[1].x - quad->corners[0].x, 144, 1.0);
    EXPECT_NEAR(quad->corners[0].x + 3.0f * k, first_corner->x, 0.5) << "frame " << k;
  }
}

TEST(AnchorOverlays, OptionMistakesAreUsageErrors) {
  AnchorOverlayOptions options;
  options.anchors = {"10"};
  EXPECT_THROW(AnchorOverlays(options, "", "", {480, 270}), UsageError);
  options.anchors = {"900,100"};
  EXPECT_THROW(AnchorOverlays(options, "", "", {480, 270}), UsageError);
  options.anchors = {"100,100,-4"};
  EXPECT_THROW(AnchorOverlays(options, "", "", {480, 270}), UsageError);
  options.anchors = {"100,100"};
  options.attach = true;
  EXPECT_THROW(AnchorOverlays(options, "", "", {480, 270}), UsageError);  // no --overlay
  options.anchors.clear();
  EXPECT_THROW(AnchorOverlays(options, "card.png", "", {480, 270}), UsageError);
  options = {};
  options.anchors = {"100,100"};
  options.method = "mosse";
  EXPECT_THROW(AnchorOverlays(options, "", "", {480, 270}), UsageError);
  EXPECT_FALSE(AnchorOverlays(AnchorOverlayOptions{}, "", "", {480, 270}).enabled());
}

}  // namespace
}  // namespace lapar
