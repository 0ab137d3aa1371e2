// Image helpers the tip detectors share.
#include "tracking/tools/tool_geometry.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/tracking/tool_test_scenes.h"

namespace lapar {
namespace {

// Halving then resizing gives what one INTER_AREA resize gives, at its size: exactly where
// there is one step, up to the halvings' rounding where there are only halvings, up to a few
// levels on the speckles' edges where a fractional step follows them (a pixel's shift would
// be off by tens of levels at every speckle).
TEST(AreaDownscale, MatchesOneAreaResize) {
  struct Case {
    cv::Size size;
    double scale;
    double max_worst, max_mean;
  };
  for (const Case& c : {Case{{640, 360}, 0.5, 0, 0}, Case{{384, 288}, 320.0 / 384, 0, 0},
                        Case{{1281, 721}, 0.25, 0, 0}, Case{{1280, 720}, 0.25, 2, 0.6},
                        Case{{1920, 1080}, 1.0 / 6, 10, 1.0}, Case{{1000, 700}, 0.32, 10, 1.0}}) {
    const cv::Mat frame = test::tissue(c.size, 7);
    cv::Mat expected, got;
    cv::resize(frame, expected, cv::Size(), c.scale, c.scale, cv::INTER_AREA);
    areaDownscale(frame, got, c.scale);
    ASSERT_EQ(got.size(), expected.size()) << c.size << " x " << c.scale;
    ASSERT_EQ(got.type(), frame.type());
    cv::Mat diff;
    cv::absdiff(got, expected, diff);
    double worst = 0;
    cv::minMaxLoc(diff.reshape(1), nullptr, &worst);
    EXPECT_LE(worst, c.max_worst) << c.size << " x " << c.scale;
    EXPECT_LE(cv::mean(diff.reshape(1))[0], c.max_mean) << c.size << " x " << c.scale;
  }
}

TEST(AreaDownscale, ScaleOneCopies) {
  const cv::Mat frame = test::tissue({64, 48}, 2);
  cv::Mat got;
  areaDownscale(frame, got, 1.0);
  EXPECT_NE(got.data, frame.data);
  EXPECT_EQ(cv::norm(got, frame, cv::NORM_INF), 0);
}

}  // namespace
}  // namespace lapar
