// The tip detectors on synthetic frames with known tips: the shaft geometry detector, the
// colour-marker detector (with its calibration step), the factory's errors.
#include "tracking/tools/tool_detector.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "media/error.h"
#include "tests/support/test_support.h"
#include "tests/tracking/tool_test_scenes.h"
#include "tracking/tools/marker_detector.h"
#include "tracking/tools/shaft_detector.h"

namespace lapar {
namespace {

const cv::Size kFrame(384, 288);

// Left tool from the left border, right tool from the right, at a few poses.
std::vector<test::DrawnTool> posesFor(int k) {
  const double a = 0.15 * k;
  test::DrawnTool left, right;
  left.tip = {150.0 + 7.3 * k, 120.0 + 4.1 * k};
  left.trocar = left.tip + cv::Point2d(-400 * std::cos(a), -400 * std::sin(a) + 150);
  right.tip = {250.0 - 5.7 * k, 170.0 - 3.3 * k};
  right.trocar = right.tip + cv::Point2d(400 * std::cos(a), -300 * std::sin(a) - 120);
  return {left, right};
}

const ToolCandidate* nearest(const std::vector<ToolCandidate>& cs, const cv::Point2d& p) {
  const ToolCandidate* best = nullptr;
  for (const auto& c : cs)
    if (!best || cv::norm(c.tip_px - p) < cv::norm(best->tip_px - p)) best = &c;
  return best;
}

TEST(ShaftDetector, FindsBothTipsWithinTwoPixels) {
  ShaftDetector detector;
  for (int k = 0; k < 6; ++k) {
    cv::Mat frame = test::tissue(kFrame, 10 + k);
    const auto tools = posesFor(k);
    for (const auto& t : tools) test::drawTool(frame, t);
    const auto found = detector.detect(frame);
    ASSERT_EQ(found.size(), 2u) << "pose " << k;
    for (const auto& t : tools) {
      const ToolCandidate* c = nearest(found, t.tip);
      EXPECT_LT(cv::norm(c->tip_px - t.tip), 2.0) << "pose " << k << " tip " << t.tip
                                                  << " found " << c->tip_px;
      // The shaft direction points back to the trocar.
      const cv::Point2d back = t.trocar - t.tip;
      EXPECT_GT(c->shaft_dir[0] * back.x + c->shaft_dir[1] * back.y, 0.9 * cv::norm(back));
      EXPECT_NEAR(c->width_px, t.width_px, 3.0);
    }
  }
}

TEST(ShaftDetector, NothingOnTissueAlone) {
  ShaftDetector detector;
  EXPECT_TRUE(detector.detect(test::tissue(kFrame, 3)).empty());
}

TEST(ShaftDetector, ADarkStripAlongTheBorderIsNotATool) {
  cv::Mat frame = test::tissue(kFrame, 4);
  cv::rectangle(frame, cv::Rect(0, 250, kFrame.width, 38), cv::Scalar(20, 20, 20), -1);
  ShaftDetector detector;
  EXPECT_TRUE(detector.detect(frame).empty());
}

TEST(ShaftDetector, ScalesWithTheFrame) {
  // The same scene at 720p: tips scale with it.
  const double s = 1280.0 / kFrame.width;
  cv::Mat frame = test::tissue({1280, 960}, 5);
  auto tools = posesFor(2);
  for (auto& t : tools) {
    t.tip *= s, t.trocar *= s, t.width_px *= s, t.jaw_px *= s;
    test::drawTool(frame, t);
  }
  const auto found = ShaftDetector().detect(frame);
  ASSERT_EQ(found.size(), 2u);
  for (const auto& t : tools) EXPECT_LT(cv::norm(nearest(found, t.tip)->tip_px - t.tip), 2.0 * s);
}

// Close to the scope (shafts 60 px wide at 720p, 100 px at 1080p: refined on the frame halved
// once and twice): the tips, widths, jaw lengths and boxes come back in the frame's own pixels.
TEST(ShaftDetector, CloseUpShaftsAreRefinedInTheFramesPixels) {
  for (const auto& [size, width] :
       {std::pair{cv::Size(1280, 720), 60.0}, std::pair{cv::Size(1920, 1080), 100.0}}) {
    const double s = size.width / 1280.0;
    cv::Mat frame = test::tissue(size, 6);
    test::DrawnTool left, right;
    left.tip = cv::Point2d(520, 330) * s;
    left.trocar = cv::Point2d(-400, -200) * s;
    right.tip = cv::Point2d(860, 420) * s;
    right.trocar = cv::Point2d(1800, 900) * s;
    for (test::DrawnTool* t : {&left, &right}) {
      t->width_px = width;
      t->jaw_px = 2.5 * width;
      test::drawTool(frame, *t);
    }
    const auto found = ShaftDetector().detect(frame);
    ASSERT_EQ(found.size(), 2u) << "width " << width;
    for (const test::DrawnTool* t : {&left, &right}) {
      const ToolCandidate* c = nearest(found, t->tip);
      // About a pixel of the frame the jaws' ends are found on (halved once or twice).
      EXPECT_LT(cv::norm(c->tip_px - t->tip), 0.06 * width)
          << "width " << width << " found " << c->tip_px << " for " << t->tip;
      EXPECT_NEAR(c->width_px, width, 0.1 * width);
      EXPECT_NEAR(c->jaw_length_px, t->jaw_px, 0.1 * t->jaw_px);
      EXPECT_TRUE(c->box_px.contains(t->tip)) << c->box_px;
    }
  }
}

// Moved across its axis a fifth of a pixel at a time, a tool's tip is found where it is to a
// fraction of a pixel, not on whole pixels: a tracker takes its velocity from the differences.
TEST(ShaftDetector, TipsFollowMotionFinerThanAPixel) {
  ShaftDetector detector;
  for (const bool open : {false, true}) {
    double worst = 0;
    for (int k = 0; k <= 10; ++k) {
      cv::Mat frame = test::tissue(kFrame, 12);
      test::DrawnTool tool;
      tool.width_px = 16;
      tool.jaw_px = 40;
      tool.opening_deg = open ? 15 : 0;
      tool.tip = {200, 140 + 0.2 * k};
      tool.trocar = tool.tip + cv::Point2d(-500, 0);
      test::drawTool(frame, tool);
      const auto found = detector.detect(frame);
      ASSERT_EQ(found.size(), 1u) << "step " << k;
      worst = std::max(worst, std::abs(found[0].tip_px.y - tool.tip.y));
    }
    EXPECT_LT(worst, 0.7) << (open ? "open" : "closed") << " jaws";
  }
}

// Open jaws: the tip is where the closed jaws would end, on the shaft's centre line, from
// either blade (not the midpoint of the blades' far ends).
// Both drawn tools found, each within 2 px of its tip; `what` says which pose failed.
void expectBothTipsWithin2Px(ShaftDetector& detector, const cv::Mat& frame,
                             const std::vector<test::DrawnTool>& tools, const std::string& what) {
  const auto found = detector.detect(frame);
  ASSERT_EQ(found.size(), 2u) << what;
  for (const auto& t : tools)
    EXPECT_LT(cv::norm(nearest(found, t.tip)->tip_px - t.tip), 2.0)
        << what << ", tip " << t.tip << " found " << nearest(found, t.tip)->tip_px;
}

TEST(ShaftDetector, OpenJawsGiveTheClosedJawTip) {
  ShaftDetector detector;
  for (int k = 0; k < 6; ++k) {
    cv::Mat frame = test::tissue(kFrame, 30 + k);
    auto tools = posesFor(k);
    tools[0].opening_deg = 8 + 3 * k;
    tools[1].opening_deg = 22 - 2 * k;
    for (const auto& t : tools) test::drawTool(frame, t);
    expectBothTipsWithin2Px(detector, frame, tools,
                            "pose " + std::to_string(k) + ", openings " +
                                std::to_string(tools[0].opening_deg) + " / " +
                                std::to_string(tools[1].opening_deg));
  }
}

// The shaft's centre line off the jaws' axis by 4-6 degrees (a short stretch of shaft in view,
// or its shading, tilts the fit): open jaws still give the tip on their own axis, the bisector
// of the two blades (one blade length along the shaft's line would be 4-6 px off).
TEST(ShaftDetector, OpenJawsPointTheWayTheirBladesDo) {
  ShaftDetector detector;
  for (int k = 0; k < 4; ++k) {
    cv::Mat frame = test::tissue(kFrame, 70 + k);
    auto tools = posesFor(k);
    for (size_t i = 0; i < tools.size(); ++i) {
      tools[i].width_px = 20;
      tools[i].jaw_px = 50;
      tools[i].opening_deg = 10 + 4 * k;
      tools[i].shaft_turn_deg = (i ? -1 : 1) * (4 + 0.7 * k);
      test::drawTool(frame, tools[i]);
    }
    expectBothTipsWithin2Px(detector, frame, tools,
                            "pose " + std::to_string(k) + ", shaft turned " +
                                std::to_string(tools[0].shaft_turn_deg) + " / " +
                                std::to_string(tools[1].shaft_turn_deg) + " deg");
  }
}

// Open jaws whose neck has left the view through the right border: with both blades in view
// the tip is where they would close; once the upper blade's end is past the top border too,
// the lower blade's end is found and flagged as one blade (it is not the tip, 21 px away).
TEST(ShaftDetector, OneBladeOfOpenJawsIsFlagged) {
  ShaftDetector detector;
  for (const double y : {33.0, 10.5}) {
    cv::Mat frame = test::tissue(kFrame, 80);
    test::DrawnTool tool;
    tool.tip = {338.0, y};
    tool.trocar = tool.tip + cv::Point2d(600, 0);
    tool.jaw_px = 60;
    tool.width_px = 24;
    tool.opening_deg = 20;
    test::drawTool(frame, tool);
    const auto found = detector.detect(frame);
    ASSERT_EQ(found.size(), 1u) << "tip at y " << y;
    const bool one_blade = y < 20;
    EXPECT_EQ(found[0].one_blade, one_blade) << "tip at y " << y;
    EXPECT_EQ(found[0].thin_blade, one_blade) << "tip at y " << y;  // too thin to be closed jaws
    if (one_blade) {
      EXPECT_GT(cv::norm(found[0].tip_px - tool.tip), 15.0) << found[0].tip_px;
      EXPECT_EQ(found[0].jaw_length_px, 0);  // the blade may be cut short by the border
    } else {
      EXPECT_LT(cv::norm(found[0].tip_px - tool.tip), 2.5) << found[0].tip_px;
      EXPECT_NEAR(found[0].jaw_length_px, 60, 6);
    }
  }
}

// Closed jaws entering through the border with their shaft past it: one blob as long as a
// blade but about twice as wide, never taken for a blade too thin to be the whole jaws.
TEST(ShaftDetector, ClosedJawsSeenAsOneBlobAreNotAThinBlade) {
  ShaftDetector detector;
  for (const double x : {150.0, 200.0, 250.0}) {
    cv::Mat frame = test::tissue(kFrame, 81);
    test::DrawnTool tool;
    tool.tip = {x, 40.0};
    tool.trocar = tool.tip + cv::Point2d(100, -600);
    tool.jaw_px = 60;
    tool.width_px = 24;
    test::drawTool(frame, tool);
    const auto found = detector.detect(frame);
    ASSERT_EQ(found.size(), 1u) << "tip at x " << x;
    EXPECT_FALSE(found[0].thin_blade) << "tip at x " << x;
    EXPECT_LT(cv::norm(found[0].tip_px - tool.tip), 3.0) << found[0].tip_px;
  }
}

// Only the jaws in the view (the shaft has left it through the border): found from the
// blades, the tip where they would close.
// One thin blade of open jaws entering through the top border, its partner and shaft past it:
// a line through the blade's own pixels, 6 degrees off it, is not its partner (taken for one,
// it makes closed jaws pointing 14 degrees off the axis).
TEST(ShaftDetector, AThinBladeIsNotItsOwnPartner) {
  ShaftDetector detector;
  for (const double opening_deg : {18.0, 24.0})
    for (const double blade_deg : {20.0, 25.0}) {
      cv::Mat frame = test::tissue(kFrame, 81);
      test::DrawnTool tool;
      tool.jaw_px = 44;
      tool.width_px = 30;
      tool.opening_deg = opening_deg;
      // The pivot just above the top border: the lower blade runs down into the view, the
      // upper one and the shaft stay above it.
      const cv::Point2d neck(150, -3);
      const double a = (blade_deg - opening_deg) * 3.14159265358979323846 / 180;
      const cv::Point2d axis(std::cos(a), std::sin(a));
      tool.tip = neck + axis * tool.jaw_px;
      tool.trocar = neck - axis * 600.0;
      test::drawTool(frame, tool);
      const auto found = detector.detect(frame);
      const std::string what =
          "blade " + std::to_string(blade_deg) + " deg, opening " + std::to_string(opening_deg);
      ASSERT_EQ(found.size(), 1u) << what;
      EXPECT_TRUE(found[0].one_blade) << what << ": tip " << found[0].tip_px;
    }
}

// The axis angle between a candidate's shaft direction and the drawn tool's, in degrees.
double axisErrorDeg(const ToolCandidate& c, const test::DrawnTool& t) {
  const cv::Point2d back = (t.trocar - t.tip) * (1 / cv::norm(t.trocar - t.tip));
  return std::acos(std::clamp(c.shaft_dir.dot(cv::Vec2d(back.x, back.y)), -1.0, 1.0)) * 180 /
         3.14159265358979323846;
}

// Closed jaws `jaw_px` long ending at `neck`, their shaft (`width_px` wide) running from it
// `axis_deg` below the x axis towards its trocar (negative: above).
test::DrawnTool toolFromNeck(cv::Point2d neck, double axis_deg, double width_px, double jaw_px) {
  const double a = axis_deg * 3.14159265358979323846 / 180;
  const cv::Point2d back(std::cos(a), std::sin(a));
  test::DrawnTool tool;
  tool.width_px = width_px;
  tool.jaw_px = jaw_px;
  tool.tip = neck - back * jaw_px;
  tool.trocar = neck + back * 600.0;
  return tool;
}

// A short stub of shaft at the border, cut at a slant, with long closed jaws: the stub's own
// blob points several degrees off the axis (up to ten, the tip 20 px off), its jaws along it.
TEST(ShaftDetector, AStubsTipLiesAlongItsJaws) {
  ShaftDetector detector;
  for (const double axis_deg : {16.0, 20.0, 25.0, 30.0, 35.0, 40.0}) {
    cv::Mat frame = test::tissue(kFrame, 82);
    // The trocar right and down.
    const test::DrawnTool tool = toolFromNeck({kFrame.width - 45.0, 150}, axis_deg, 30, 75);
    test::drawTool(frame, tool);
    const auto found = detector.detect(frame);
    ASSERT_EQ(found.size(), 1u) << axis_deg << " deg";
    const ToolCandidate& c = found[0];
    EXPECT_LT(axisErrorDeg(c, tool), 2.0) << axis_deg << " deg: " << c.shaft_dir;
    // The jaw length is measured from the neck, found on a short stub: a few pixels along.
    EXPECT_LT(cv::norm(c.tip_px - tool.tip), 0.15 * tool.width_px)
        << axis_deg << " deg: " << c.tip_px << " for " << tool.tip;
  }
}

// A shaft entering along the top border at a shallow angle, its upper edge cut by the frame
// soon behind the neck: the centre of what is seen of it drifts into the picture, and its
// centre line must not tilt with it (by 9 degrees, the tip 17 px off).
TEST(ShaftDetector, AShaftCutAlongTheBorderKeepsItsAxis) {
  ShaftDetector detector;
  for (const double axis_deg : {20.0, 25.0, 30.0, 35.0}) {
    cv::Mat frame = test::tissue(kFrame, 91);
    // The trocar right and up.
    const test::DrawnTool tool = toolFromNeck({kFrame.width - 150.0, 32}, -axis_deg, 24, 60);
    test::drawTool(frame, tool);
    const auto found = detector.detect(frame);
    ASSERT_EQ(found.size(), 1u) << axis_deg << " deg";
    EXPECT_LT(axisErrorDeg(found[0], tool), 2.0) << axis_deg << " deg: " << found[0].shaft_dir;
    EXPECT_LT(cv::norm(found[0].tip_px - tool.tip), 2.0)
        << axis_deg << " deg: " << found[0].tip_px << " for " << tool.tip;
  }
}

// The printed rings of a target crossing a short stretch of shaft at the border: their dark
// pixels beside the shaft are not the shaft's (a mean across the shaft would tilt its axis 8
// degrees).
TEST(ShaftDetector, DarkRingsAcrossTheShaftDoNotTiltIt) {
  ShaftDetector detector;
  for (const double behind : {25.0, 40.0}) {
    cv::Mat frame = test::tissue(kFrame, 93);
    const cv::Point2d neck(kFrame.width - 85.0, 150);
    const test::DrawnTool tool = toolFromNeck(neck, 0, 26, 65);
    test::drawTool(frame, tool);
    // Two rings whose arcs cross the shaft `behind` the neck at a slant, below it more than above.
    const cv::Point centre(cvRound(neck.x + behind) - 100, 230);
    for (const int radius : {120, 130})
      cv::circle(frame, centre, radius, cv::Scalar(20, 20, 22), 3, cv::LINE_AA);
    const auto found = detector.detect(frame);
    ASSERT_EQ(found.size(), 1u) << "rings " << behind << " px behind";
    EXPECT_LT(axisErrorDeg(found[0], tool), 2.0)
        << "rings " << behind << " px behind: " << found[0].shaft_dir;
    // Closed jaws' far ends on speckled tissue put the tip up to 2.6 px across the axis.
    EXPECT_LT(cv::norm(found[0].tip_px - tool.tip), 3.0)
        << "rings " << behind << " px behind: " << found[0].tip_px << " for " << tool.tip;
  }
}

TEST(ShaftDetector, JawsWithoutTheirShaftAreFound) {
  ShaftDetector detector;
  for (int k = 0; k < 4; ++k) {
    cv::Mat frame = test::tissue(kFrame, 40 + k);
    test::DrawnTool t;
    t.tip = {22.0 + 2 * k, 100.0 + 25 * k};
    const double a = 0.2 * k - 0.3;
    t.trocar = t.tip + cv::Point2d(-400 * std::cos(a), -400 * std::sin(a));
    t.jaw_px = 40;
    t.opening_deg = 10 + 3 * k;
    test::drawTool(frame, t);
    const auto found = detector.detect(frame);
    ASSERT_EQ(found.size(), 1u) << "pose " << k;
    EXPECT_LT(cv::norm(found[0].tip_px - t.tip), 3.0)
        << "pose " << k << " tip " << t.tip << " found " << found[0].tip_px;
    EXPECT_LT(found[0].shaft_dir[0], -0.8) << "pose " << k;  // back towards the left border
  }
}

// A blade from `pivot` at `angle` (radians), `length` long and `width` wide.
void drawBlade(cv::Mat& frame, cv::Point2d pivot, double angle, double length, double width) {
  const cv::Point2d dir(std::cos(angle), std::sin(angle)), side(-dir.y, dir.x);
  const cv::Point2d end = pivot + dir * length;
  test::fillQuad(frame, {pivot + side * (width / 2), end + side * (width / 2),
                         end - side * (width / 2), pivot - side * (width / 2)},
                 cv::Scalar(170, 168, 165));
}

// Jaws without their shaft, one blade seen edge-on: 2.5 px wide in a 640 px frame, it blends
// into the tissue at the segmentation's width (320 px). Its partner is found along a line
// through their common pivot, and the tip is where the two would close (the thick blade's own
// far end is 29 and 46 px off in two of the three poses).
TEST(ShaftDetector, AThinPartnerBladeIsFoundAlongItsLine) {
  ShaftDetector detector;
  for (int k = 0; k < 3; ++k) {
    cv::Mat frame = test::tissue({640, 480}, 50 + k);
    const cv::Point2d pivot(-50.0, 150.0 + 66 * k);
    const double axis = 0.15 * k - 0.1, half = (10 + 3 * k) * CV_PI / 180, length = 167;
    drawBlade(frame, pivot, axis - half, length, 8.0);
    drawBlade(frame, pivot, axis + half, length, 2.5);
    const cv::Point2d tip = pivot + cv::Point2d(std::cos(axis), std::sin(axis)) * length;
    const auto found = detector.detect(frame);
    ASSERT_EQ(found.size(), 1u) << "pose " << k;
    EXPECT_LT(cv::norm(found[0].tip_px - tip), 4.0)
        << "pose " << k << " tip " << tip << " found " << found[0].tip_px;
    EXPECT_LT(found[0].shaft_dir[0], -0.9) << "pose " << k;
  }
}

// Where the jaws pivot is seen (behind their shaft's end, or where two lone blades meet, or
// along a thin partner's line) the candidate says how long they are, for a tracker to place the
// tip once only one blade is left; one blade alone cannot say.
TEST(ShaftDetector, JawsSayHowLongTheyAre) {
  ShaftDetector detector;
  for (int k = 0; k < 4; ++k) {
    cv::Mat frame = test::tissue(kFrame, 90 + k);
    auto tools = posesFor(k);
    for (auto& t : tools) {
      t.jaw_px = 34 + 4 * k;
      t.opening_deg = 6 * k;
      test::drawTool(frame, t);
    }
    const auto found = detector.detect(frame);
    ASSERT_EQ(found.size(), 2u) << "pose " << k;
    for (const auto& t : tools)
      EXPECT_NEAR(nearest(found, t.tip)->jaw_length_px, t.jaw_px, 0.1 * t.jaw_px)
          << "pose " << k << ", opening " << t.opening_deg;
  }
  cv::Mat lone = test::tissue(kFrame, 95);
  test::DrawnTool jaws;  // no shaft in view: two blades meeting past the left border
  jaws.tip = {26.0, 120.0};
  jaws.trocar = jaws.tip + cv::Point2d(-400, 30);
  jaws.jaw_px = 40;
  jaws.opening_deg = 14;
  test::drawTool(lone, jaws);
  auto found = detector.detect(lone);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_NEAR(found[0].jaw_length_px, 40, 4);
  cv::Mat thin = test::tissue({640, 480}, 96);
  drawBlade(thin, {-50, 200}, -0.25, 167, 8.0);
  drawBlade(thin, {-50, 200}, 0.15, 167, 2.5);
  found = detector.detect(thin);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_NEAR(found[0].jaw_length_px, 167, 8);
}

// Closed jaws with the far half of one blade hidden (under tissue, or lost where the closed
// blades overlap): the tip is the whole blade's end, not the mean of the two blades' ends
// (7-8 px short).
TEST(ShaftDetector, AHalfHiddenBladeDoesNotShortenTheTip) {
  ShaftDetector detector;
  for (int k = 0; k < 4; ++k) {
    const cv::Mat clean = test::tissue(kFrame, 60 + k);
    cv::Mat frame = clean.clone();
    const test::DrawnTool t = posesFor(k)[k % 2];
    test::drawTool(frame, t);
    const cv::Point2d neck = test::neckOf(t), axis = t.tip - neck;
    const cv::Point2d across = cv::Point2d(-axis.y, axis.x) * (1 / cv::norm(axis));
    const cv::Point2d from = neck + axis * 0.45, to = t.tip + axis * 0.2;
    cv::Mat hidden = cv::Mat::zeros(kFrame, CV_8UC1);
    test::fillQuad(hidden, {from, to, to - across * t.width_px, from - across * t.width_px},
                   cv::Scalar(255));
    clean.copyTo(frame, hidden);
    const auto found = detector.detect(frame);
    ASSERT_EQ(found.size(), 1u) << "pose " << k;
    EXPECT_LT(cv::norm(found[0].tip_px - t.tip), 2.5)
        << "pose " << k << " tip " << t.tip << " found " << found[0].tip_px;
  }
}

// The black outside of the picture (an endoscope's ring, a corner past the plate) is neither a
// shaft nor something a shaft hides behind: a shaft that enters through it is found; darkened,
// desaturated tissue in a vignetted corner is not a shaft.
TEST(ShaftDetector, TheOutsideOfThePictureAndVignettingAreNotTools) {
  cv::Mat frame = test::tissue(kFrame, 50);
  // Vignetting: the corners darker and greyer.
  for (int y = 0; y < frame.rows; ++y)
    for (int x = 0; x < frame.cols; ++x) {
      const double r = cv::norm(cv::Point2d(x - 192, y - 144)) / 240.0;
      const double g = std::clamp(1.25 - 0.9 * r * r, 0.35, 1.0);
      cv::Vec3b& p = frame.at<cv::Vec3b>(y, x);
      const double mean = (p[0] + p[1] + p[2]) / 3.0;
      for (int c = 0; c < 3; ++c) p[c] = cv::saturate_cast<uchar>(g * (0.7 * p[c] + 0.3 * mean));
    }
  test::DrawnTool t;
  t.tip = {200, 110};
  t.trocar = {-300, -260};
  test::drawTool(frame, t);
  // A black corner outside the picture, over which the shaft is seen leaving the view.
  cv::Mat outside = cv::Mat::zeros(frame.size(), CV_8UC1);
  std::vector<cv::Point> corner{{0, 0}, {150, 0}, {0, 130}};
  cv::fillConvexPoly(outside, corner, 255);
  frame.setTo(cv::Scalar(10, 10, 10), outside);
  ShaftDetector detector;
  const auto found = detector.detect(frame);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_LT(cv::norm(found[0].tip_px - t.tip), 2.0) << found[0].tip_px;
}

// Two close-up shafts crossing a twelfth of the border are its darkest twentieth, the level
// the outside of the picture is judged by; they cross the border and run inwards, while the
// outside runs along it, so they stay shafts (not cut to half their length).
TEST(ShaftDetector, CloseUpShaftsAreNotTakenForTheOutsideOfThePicture) {
  cv::Mat frame = test::tissue(kFrame, 14);
  test::DrawnTool left, right;
  left.tip = {190, 110};
  left.trocar = {-400, -40};
  right.tip = {170, 200};
  right.trocar = {800, 330};
  for (test::DrawnTool* t : {&left, &right}) {
    t->width_px = 44;
    t->jaw_px = 100;
    test::drawTool(frame, *t);
  }
  const auto found = ShaftDetector().detect(frame);
  ASSERT_EQ(found.size(), 2u);
  for (const test::DrawnTool* t : {&left, &right}) {
    const ToolCandidate* c = nearest(found, t->tip);
    EXPECT_LT(cv::norm(c->tip_px - t->tip), 3.0) << c->tip_px << " for " << t->tip;
    EXPECT_NEAR(c->width_px, t->width_px, 0.1 * t->width_px);
    EXPECT_NEAR(c->jaw_length_px, t->jaw_px, 0.1 * t->jaw_px);
  }
}

// Footage with a thin black letterbox all round (6 px at 384 px wide, noisy from the codec):
// the shafts run into it, and it must not join them into one blob with the frame.
TEST(ShaftDetector, ShaftsEnteringThroughAThinLetterboxAreFound) {
  cv::Mat frame = test::tissue(kFrame, 12);
  const auto tools = posesFor(2);
  for (const auto& t : tools) test::drawTool(frame, t);
  cv::Mat bars(frame.size(), CV_8UC3);
  cv::randu(bars, cv::Scalar(18, 18, 18), cv::Scalar(30, 30, 30));
  cv::Mat ring(frame.size(), CV_8UC1, cv::Scalar(255));
  ring(cv::Rect(6, 6, kFrame.width - 12, kFrame.height - 12)).setTo(0);
  bars.copyTo(frame, ring);
  ShaftDetector detector;
  const auto found = detector.detect(frame);
  ASSERT_EQ(found.size(), 2u);
  for (const auto& t : tools)
    EXPECT_LT(cv::norm(nearest(found, t.tip)->tip_px - t.tip), 2.0) << t.tip;
}

TEST(ColourMarkerDetector, CalibratedBandsGiveTheTips) {
  const cv::Scalar green(60, 190, 50), blue(200, 90, 30);
  // Calibration: sample each band's colour where the user clicked, then the tip offset.
  cv::Mat first = test::tissue(kFrame, 20);
  const auto l0 = test::bandedTool({140, 130}, {-300, 40}, green);
  const auto r0 = test::bandedTool({260, 150}, {700, 60}, blue);
  test::drawTool(first, l0);
  test::drawTool(first, r0);
  MarkerDetectorParams params;
  for (const auto& [tool, name] : {std::pair{l0, "left"}, std::pair{r0, "right"}}) {
    const cv::Point2d band_centre = test::bandCentre(tool);
    params.markers.push_back(sampleMarkerColour(
        first, cv::Rect(cvRound(band_centre.x) - 3, cvRound(band_centre.y) - 3, 7, 7), name));
  }
  for (size_t i = 0; i < 2; ++i) {
    const auto band = ColourMarkerDetector(params).detect(first);
    const auto& tool = i == 0 ? l0 : r0;
    const ToolCandidate* c = nearest(band, tool.tip);
    ASSERT_NE(c, nullptr);
    params.markers[i].tip_offset_widths = tipOffsetWidths(*c, tool.tip);
  }
  ColourMarkerDetector detector(params);
  for (int k = 0; k < 5; ++k) {
    cv::Mat frame = test::tissue(kFrame, 30 + k);
    const auto l = test::bandedTool({120.0 + 9 * k, 110.0 + 6 * k}, {-300, 20.0 + 30 * k}, green);
    const auto r = test::bandedTool({280.0 - 8 * k, 170.0 - 5 * k}, {700, 90.0 - 20 * k}, blue);
    test::drawTool(frame, l);
    test::drawTool(frame, r);
    const auto found = detector.detect(frame);
    ASSERT_EQ(found.size(), 2u) << "frame " << k;
    for (const auto& c : found) {
      const auto& truth = c.label == "left" ? l : r;
      EXPECT_LT(cv::norm(c.tip_px - truth.tip), 2.0)
          << c.label << " frame " << k << " at " << c.tip_px << ", truth " << truth.tip;
    }
  }
}

TEST(ColourMarkerDetector, SamplingAnUncolouredRegionSaysSo) {
  cv::Mat frame(kFrame, CV_8UC3, cv::Scalar(90, 90, 90));
  try {
    sampleMarkerColour(frame, cv::Rect(10, 10, 20, 20), "left");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("coloured pixels"), std::string::npos) << e.what();
  }
}

TEST(ColourMarkerDetector, MarkerFileRoundTrips) {
  const auto dir = test::scratchDir("marker_file");
  MarkerDetectorParams p = defaultMarkerParams();
  p.markers[1].tip_offset_widths = 2.5;
  writeMarkerFile(dir / "markers.yml", p);
  const MarkerDetectorParams q = readMarkerFile(dir / "markers.yml");
  ASSERT_EQ(q.markers.size(), 2u);
  EXPECT_EQ(q.markers[1].tool, "right");
  EXPECT_EQ(q.markers[1].hue_lo, p.markers[1].hue_lo);
  EXPECT_DOUBLE_EQ(q.markers[1].tip_offset_widths, 2.5);
  EXPECT_EQ(createToolDetector((dir / "markers.yml").string())->name(), "marker");
}

using test::errorOf;

TEST(ColourMarkerDetector, BadMarkerFileNamesFileLineAndKey) {
  const auto dir = test::scratchDir("marker_file_bad");
  const auto path = dir / "markers.yml";
  std::ofstream(path) << "%YAML:1.0\n---\ndetector: marker\nmarkers:\n"
                         "  - { tool: left, hue: [40, 85], saturation: [90, 255] }\n"
                         "  - { tool: right, hue: [95, 400], saturation: [90, 255] }\n";
  const std::string message = errorOf([&] { readMarkerFile(path); });
  EXPECT_NE(message.find(path.string() + ":4: markers: item 2: hue"), std::string::npos)
      << message;
  EXPECT_NE(message.find("[0, 179]"), std::string::npos) << message;
}

TEST(ToolDetectorFactory, NamesAndErrors) {
  EXPECT_EQ(createToolDetector("shaft")->name(), "shaft");
  EXPECT_EQ(createToolDetector("marker")->name(), "marker");
  EXPECT_THROW(createToolDetector("haar"), UsageError);
  const auto dir = test::scratchDir("detector_factory");
  EXPECT_NE(errorOf([&] { createToolDetector((dir / "none.yml").string()); })
                .find("none.yml: cannot open"),
            std::string::npos);
  std::ofstream(dir / "empty.yml") << "\n";
  EXPECT_NE(errorOf([&] { createToolDetector((dir / "empty.yml").string()); }).find("empty"),
            std::string::npos);
  std::ofstream(dir / "other.yml") << "%YAML:1.0\n---\nwidth: 3\n";
  const std::string m = errorOf([&] { createToolDetector((dir / "other.yml").string()); });
  EXPECT_NE(m.find("other.yml: detector: missing"), std::string::npos) << m;
  std::ofstream(dir / "broken.yml") << "%YAML:1.0\n---\ndetector: trained\n  window_px: [\n";
  const std::string b = errorOf([&] { createToolDetector((dir / "broken.yml").string()); });
  EXPECT_NE(b.find("broken.yml"), std::string::npos) << b;
}

TEST(SuppressNearby, KeepsTheBestOfEachCluster) {
  std::vector<ToolCandidate> cs(3);
  cs[0].tip_px = {10, 10}, cs[0].score = 0.5;
  cs[1].tip_px = {12, 10}, cs[1].score = 0.9;
  cs[2].tip_px = {50, 10}, cs[2].score = 0.2;
  const auto kept = suppressNearby(cs, 5);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_DOUBLE_EQ(kept[0].score, 0.9);
  EXPECT_DOUBLE_EQ(kept[1].tip_px.x, 50);
}

}  // namespace
}  // namespace lapar
