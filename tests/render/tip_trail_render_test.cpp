// Tip markers and fading trails drawn by the compositor on llvmpipe: one 720p frame written for
// review (test-scratch/tip_trail_render/tips_720p.png); the ring takes the hand's colour, the
// trail fades, and the picture away from them is untouched.
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "lesson/draw/tip_trail.h"
#include "render/compositor/compositor.h"
#include "tests/render/gl_test.h"
#include "tests/support/golden_image.h"
#include "tests/support/test_support.h"

namespace lapar {
namespace {

class TipTrailRenderTest : public test::GlTest {};

cv::Point2d leftTip(int i) { return {300 + 250 * std::sin(i / 30.0), 360 + 120 * std::cos(i / 21.0)}; }
cv::Point2d rightTip(int i) { return {900 - 3.0 * i, 300 + 80 * std::sin(i / 15.0)}; }

TEST_F(TipTrailRenderTest, RingsAndFadingTrailsAt720p) {
  const cv::Size size(1280, 720);
  TipTrail trail;
  const int frames = 75;
  for (int i = 0; i < frames; ++i) {
    ToolState l, r;
    l.id = "left", l.tip_px = leftTip(i), l.visibility = ToolVisibility::kVisible;
    r.id = "right", r.tip_px = rightTip(i);
    r.visibility = i > 60 ? ToolVisibility::kOccluded : ToolVisibility::kVisible;
    trail.add(static_cast<int64_t>(i * 1e6 / 30), {l, r});
  }
  DrawList list;
  trail.append(static_cast<int64_t>((frames - 1) * 1e6 / 30), size, list);

  CompositorOptions options;
  options.width = size.width;
  options.height = size.height;
  Compositor compositor(options);
  Frame frame;
  frame.image = cv::Mat(size, CV_8UC3, cv::Scalar(60, 70, 150));  // BGR tissue tone
  compositor.beginFrame(frame);
  compositor.draw(list);
  compositor.composeRgba();
  const cv::Mat rgba = compositor.readRgba();
  test::writeRgbaPng((test::scratchDir("tip_trail_render") / "tips_720p.png").string(), rgba);

  // On the left tip's ring (radius 14 px at 1080p -> 9.3 px): cyan.
  const cv::Point2d tip = leftTip(frames - 1);
  const cv::Vec4b on_ring = rgba.at<cv::Vec4b>(cvRound(tip.y), cvRound(tip.x + 14.0 * 720 / 1080));
  EXPECT_LT(on_ring[0], 110);  // R
  EXPECT_GT(on_ring[2], 200);  // B
  // The newest trail is strong, the oldest faint: compare blue at each end of the left trail.
  const cv::Vec4b newest = rgba.at<cv::Vec4b>(cvRound(leftTip(frames - 8).y),
                                              cvRound(leftTip(frames - 8).x));
  const cv::Vec4b oldest = rgba.at<cv::Vec4b>(cvRound(leftTip(frames - 58).y),
                                              cvRound(leftTip(frames - 58).x));
  EXPECT_GT(newest[2] - 60, 2 * (oldest[2] - 60));
  EXPECT_GT(oldest[2], 61);  // but still there
  // Far from everything: the background (RGB 150, 70, 60).
  const cv::Vec4b far = rgba.at<cv::Vec4b>(700, 1270);
  EXPECT_NEAR(far[0], 150, 2);
  EXPECT_NEAR(far[1], 70, 2);
  EXPECT_NEAR(far[2], 60, 2);
}

}  // namespace
}  // namespace lapar
