// A lesson's detector settings reach the tip detector its session tracks with: marker colours
// (degrees and fractions into OpenCV's units, per hand), shaft settings (reference-frame pixels
// into fractions), and a band in a colour only the lesson names is found.
#include <gtest/gtest.h>

#include "app/session/lesson_detectors.h"
#include "tests/tracking/tool_test_scenes.h"

namespace lapar {
namespace {

Instrument instrument(const std::string& id, Hand hand, std::optional<DetectorSettings> d) {
  Instrument i;
  i.id = id;
  i.hand = hand;
  i.detector = std::move(d);
  return i;
}

TEST(LessonDetectors, MarkerSettingsBecomeItsColours) {
  Lesson lesson;
  MarkerDetectorSettings red{.hue_deg = {340, 20},
                             .saturation = std::array<double, 2>{0.5, 1.0},
                             .min_value = 0.2,
                             .min_area_px = 30,
                             .tip_offset_widths = 1.5,
                             .width_mm = 4.5};
  MarkerDetectorSettings yellow{.hue_deg = {45, 70}};
  lesson.instruments = {instrument("grasper", Hand::kLeft, red),
                        instrument("scissors", Hand::kRight, yellow)};
  const MarkerDetectorParams p = markerParamsOf(lesson);
  ASSERT_EQ(p.markers.size(), 2u);
  EXPECT_EQ(p.markers[0].tool, "left");
  EXPECT_EQ(p.markers[0].hue_lo, 170);  // wraps through red
  EXPECT_EQ(p.markers[0].hue_hi, 10);
  EXPECT_EQ(p.markers[0].sat_lo, 128);
  EXPECT_EQ(p.markers[0].sat_hi, 255);
  EXPECT_EQ(p.markers[0].val_lo, 51);
  EXPECT_EQ(p.min_area_px, 30);
  EXPECT_EQ(p.markers[0].tip_offset_widths, 1.5);
  EXPECT_EQ(p.markers[0].width_mm, 4.5);
  EXPECT_EQ(p.markers[1].tool, "right");
  EXPECT_EQ(p.markers[1].hue_lo, 23);
  EXPECT_EQ(p.markers[1].hue_hi, 35);
  EXPECT_EQ(p.markers[1].sat_lo, defaultMarkerParams().markers[0].sat_lo);  // unset: default
  EXPECT_EQ(p.markers[1].tip_offset_widths, 0);
  EXPECT_EQ(p.markers[1].width_mm, 0);  // unknown: no monocular depth
  auto detector = lessonToolDetector(lesson, {640, 480});
  EXPECT_EQ(detector->name(), "marker");
  EXPECT_EQ(detector->tools(), (std::vector<std::string>{"left", "right"}));
}

// A calibrated colour in the lesson's units comes back as the same colour.
TEST(LessonDetectors, ACalibratedColourRoundTripsThroughTheLessonsUnits) {
  MarkerColour c;
  c.tool = "right";
  c.hue_lo = 172, c.hue_hi = 8, c.sat_lo = 97, c.sat_hi = 255, c.val_lo = 38;
  c.tip_offset_widths = 1.75, c.width_mm = 4.5;
  Lesson lesson;
  lesson.instruments = {instrument("scissors", Hand::kRight, lessonMarkerSettings(c))};
  const MarkerColour back = markerParamsOf(lesson).markers.at(0);
  EXPECT_EQ(back.tool, "right");
  EXPECT_EQ(back.hue_lo, 172);
  EXPECT_EQ(back.hue_hi, 8);
  EXPECT_EQ(back.sat_lo, 97);
  EXPECT_EQ(back.sat_hi, 255);
  EXPECT_EQ(back.val_lo, 38);
  EXPECT_EQ(back.tip_offset_widths, 1.75);
  EXPECT_EQ(back.width_mm, 4.5);
}

TEST(LessonDetectors, ShaftSettingsAreApplied) {
  Lesson lesson;
  lesson.instruments = {instrument("left", Hand::kLeft, std::nullopt),
                        instrument("right", Hand::kRight,
                                   ShaftDetectorSettings{.max_saturation = 0.3,
                                                         .min_length_px = 60})};
  auto detector = lessonToolDetector(lesson, {640, 480});
  const auto* shaft = dynamic_cast<const ShaftDetector*>(detector.get());
  ASSERT_NE(shaft, nullptr);
  EXPECT_DOUBLE_EQ(shaft->params().sat_max, 0.3);
  EXPECT_DOUBLE_EQ(shaft->params().min_length_frac, 60.0 / 800.0);
  // No settings: the detector's defaults.
  lesson.instruments = {instrument("left", Hand::kLeft, ShaftDetectorSettings{})};
  detector = lessonToolDetector(lesson, {640, 480});
  shaft = dynamic_cast<const ShaftDetector*>(detector.get());
  ASSERT_NE(shaft, nullptr);
  EXPECT_DOUBLE_EQ(shaft->params().min_length_frac, ShaftDetectorParams{}.min_length_frac);
  lesson.instruments.clear();
  EXPECT_EQ(lessonToolDetector(lesson, {640, 480})->name(), "shaft");
}

// A lesson applies its instruments' band colours, not only the detector's type: a yellow band
// named by the lesson is looked for in yellow, not in the default green and blue.
TEST(LessonDetectors, ABandOfTheLessonsColourIsFound) {
  Lesson lesson;
  lesson.instruments = {instrument("right", Hand::kRight, MarkerDetectorSettings{.hue_deg = {45, 70}})};
  cv::Mat frame = test::tissue({384, 288}, 3);
  test::DrawnTool tool;
  tool.tip = {200, 150};
  tool.trocar = {700, 20};
  tool.band = cv::Scalar(0, 220, 230);  // BGR yellow, hue 57 degrees
  tool.band_px = 36;
  test::drawTool(frame, tool);
  EXPECT_TRUE(ColourMarkerDetector(defaultMarkerParams()).detect(frame).empty());
  const auto found = lessonToolDetector(lesson, frame.size())->detect(frame);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].label, "right");
  EXPECT_LT(cv::norm(found[0].tip_px - tool.tip), 40.0);  // the band's end: no tip offset set
}

}  // namespace
}  // namespace lapar
