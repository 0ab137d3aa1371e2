// The motion-metric HUD drawn by the compositor on llvmpipe at 720p and 1080p: a golden image
// at 720p (reviewed), the 1080p frame written for review, and the HUD's area only touched.
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "lesson/draw/hud.h"
#include "render/compositor/compositor.h"
#include "tests/render/gl_test.h"
#include "tests/support/golden_image.h"
#include "tests/support/test_support.h"

namespace lapar {
namespace {

// A seeded, tissue-coloured picture for the HUD to sit on.
cv::Mat background(cv::Size size) {
  cv::Mat bgr(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(60 + 40.0 * y / size.height),
                                          static_cast<uchar>(70 + 30.0 * x / size.width),
                                          static_cast<uchar>(150 + 60.0 * x / size.width));
  cv::RNG rng(7);
  for (int i = 0; i < 30; ++i)
    cv::circle(bgr, {rng.uniform(0, size.width), rng.uniform(0, size.height)},
               rng.uniform(10, size.height / 5),
               cv::Scalar(rng.uniform(40, 120), rng.uniform(50, 130), rng.uniform(120, 230)),
               cv::FILLED, cv::LINE_AA);
  cv::GaussianBlur(bgr, bgr, {0, 0}, size.height / 200.0);
  return bgr;
}

// Live values after 12 s: the right hand circling, the left hand seen until 10 s.
LiveMetrics liveValues() {
  MotionAnalyzer analyzer(LengthUnit::kMillimetre, true, MotionSettings{});
  analyzer.beginStep("transfer", 0);
  for (int i = 0; i <= 720; ++i) {
    const double t = i / 60.0;
    const double angle = t < 6 ? 1.2 * t : 7.2 + 0.4 * (t - 6);  // slowing down at 6 s
    analyzer.add("right", {t, {35 * std::cos(angle), 20 * std::sin(angle), 80}, true});
    const bool seen = t < 10;
    analyzer.add("left", {t, {-30 + 10 * std::sin(0.8 * t), 15 * std::cos(0.5 * t), 90}, seen});
  }
  return analyzer.live();
}

ReferenceBands bands() {
  return parseReferenceBands(R"({"units": "mm", "metrics": {
      "path_length": {"good": [null, 300]},
      "idle_time_pct": {"good": [null, 10], "acceptable": [null, 25]},
      "motion_smoothness": {"good": [null, 50], "acceptable": [null, 2000]}}})",
                             "bands");
}

cv::Mat renderHud(cv::Size size) {
  const LiveMetrics live = liveValues();
  const ReferenceBands b = bands();
  HudConfig config;
  config.tools = {"left", "right"};
  config.dominant = "right";
  DrawList list;
  appendHud(live, LengthUnit::kMillimetre, &b, config, size, list);
  CompositorOptions options;
  options.width = size.width;
  options.height = size.height;
  Compositor compositor(options);
  Frame frame;
  frame.image = background(size);
  compositor.beginFrame(frame);
  compositor.draw(list);
  compositor.composeRgba();
  return compositor.readRgba();
}

class HudRenderTest : public test::GlTest {};

TEST_F(HudRenderTest, At720pMatchesTheGolden) {
  const cv::Mat rgba = renderHud({1280, 720});
  test::writeRgbaPng((test::scratchDir("hud_render_720p") / "hud_720p.png").string(), rgba);
  // Text edges differ by a few levels between FreeType builds; the layout may not move.
  EXPECT_TRUE(test::matchesGolden("hud_720p", rgba, {.max_channel_delta = 24, .max_fraction_over = 0.002}));
}

TEST_F(HudRenderTest, At1080pOnlyTheHudChangesThePicture) {
  const cv::Size size(1920, 1080);
  const cv::Mat rgba = renderHud(size);
  test::writeRgbaPng((test::scratchDir("hud_render_1080p") / "hud_1080p.png").string(), rgba);
  cv::Mat expected;
  cv::cvtColor(background(size), expected, cv::COLOR_BGR2RGBA);
  cv::Mat diff;
  cv::absdiff(rgba, expected, diff);
  cv::Mat changed;
  cv::cvtColor(diff, changed, cv::COLOR_RGBA2GRAY);
  const cv::Rect touched = cv::boundingRect(changed > 8);
  // Panels on the left (24 px margin, 400 px wide) and the warning banner at the top centre.
  EXPECT_GE(touched.x, 20);
  EXPECT_LE(touched.y, 30);
  EXPECT_LT(touched.br().x, size.width - 500);
  EXPECT_LT(touched.br().y, size.height - 100);
  // The panel darkens the picture under it.
  EXPECT_LT(cv::mean(rgba(cv::Rect(40, 300, 300, 10)))[0], cv::mean(expected(cv::Rect(40, 300, 300, 10)))[0]);
}

}  // namespace
}  // namespace lapar
