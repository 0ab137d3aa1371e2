// Tracks and steps CSV files: lapar's tips format, the generic t_s,tool,x,y[,z] with units,
// and errors that name the file, line and column.
#include <gtest/gtest.h>

#include "media/error.h"
#include "tests/support/test_support.h"
#include "tracking/motion/motion_tracks.h"

namespace lapar {
namespace {

using test::errorOf;

const char* const kTips =
    "frame,t_s,tool,x_px,y_px,x_mm,y_mm,z_mm,state,confidence\n"
    "0,0.000,left,100.5,200,10,20,80,visible,0.9\n"
    "0,0.000,right,300,210,,,,occluded,0.2\n"
    "1,0.033,left,101,201,10.1,20,80.5,visible,0.9\n"
    "1,0.033,right,,,,,,out_of_view,0\n";

TEST(MotionTracks, ReadsLaparTipsInMillimetresWhenCalibrated) {
  const TrackSet set = parseTracksCsv(kTips, "tips.csv", InputUnits::kAuto);
  EXPECT_EQ(set.unit, LengthUnit::kMillimetre);
  EXPECT_TRUE(set.has_depth);
  ASSERT_EQ(set.tools.size(), 2u);
  EXPECT_EQ(set.tools[0].tool, "left");
  EXPECT_EQ(set.tools[0].samples[1].p, cv::Point3d(10.1, 20, 80.5));
  EXPECT_FALSE(set.tools[1].samples[0].visible);
  const TrackSet px = parseTracksCsv(kTips, "tips.csv", InputUnits::kPixel);
  EXPECT_EQ(px.unit, LengthUnit::kPixel);
  EXPECT_FALSE(px.has_depth);
  EXPECT_EQ(px.tools[0].samples[0].p, cv::Point3d(100.5, 200, 0));
}

TEST(MotionTracks, UncalibratedTipsArePixels) {
  const TrackSet set = parseTracksCsv(
      "frame,t_s,tool,x_px,y_px,x_mm,y_mm,z_mm,state,confidence\r\n"
      "0,0.0,left,1,2,,,,visible,1\r\n0,0.0,left,3,4,5,6,7,visible,1\r\n",
      "tips.csv", InputUnits::kAuto);
  EXPECT_EQ(set.unit, LengthUnit::kPixel);
  ASSERT_EQ(set.notes.size(), 1u);  // half of them had millimetres
  EXPECT_NE(errorOf([] {
              parseTracksCsv("frame,t_s,tool,x_px,y_px,x_mm,y_mm,z_mm,state,confidence\n"
                             "0,0.0,left,1,2,,,,visible,1\n",
                             "tips.csv", InputUnits::kMillimetre);
            }).find("tips.csv:2:1: --units mm"),
            std::string::npos);
}

TEST(MotionTracks, GenericCsvInMetresBecomesMillimetres) {
  const TrackSet set =
      parseTracksCsv("t_s,tool,x,y,z\n0,left,0.01,0.02,0.1\n0.1,left,,,\n", "g.csv",
                     InputUnits::kMetre);
  EXPECT_EQ(set.unit, LengthUnit::kMillimetre);
  EXPECT_TRUE(set.has_depth);
  EXPECT_NEAR(set.tools[0].samples[0].p.x, 10.0, 1e-12);
  EXPECT_NEAR(set.tools[0].samples[0].p.z, 100.0, 1e-12);
  EXPECT_FALSE(set.tools[0].samples[1].visible);
  const TrackSet flat = parseTracksCsv("t_s,tool,x,y\n0,r,5,6\n", "g.csv", InputUnits::kPixel);
  EXPECT_FALSE(flat.has_depth);
  EXPECT_EQ(flat.unit, LengthUnit::kPixel);
}

TEST(MotionTracks, ErrorsNameFileLineAndColumn) {
  EXPECT_EQ(errorOf([] { parseTracksCsv("t_s,tool,x,y\n0,left,1,abc\n", "a.csv", InputUnits::kPixel); }),
            "a.csv:2:10: y: expected a number, got \"abc\"");
  EXPECT_EQ(errorOf([] { parseTracksCsv("t_s,tool,x,y\n0,left,1\n", "a.csv", InputUnits::kPixel); }),
            "a.csv:2:1: expected 4 comma-separated fields, got 3");
  EXPECT_EQ(errorOf([] { parseTracksCsv("t_s,tool,x,y\n0,left,1,\n", "a.csv", InputUnits::kPixel); }),
            "a.csv:2:10: x and y are given together (a detected tip) or all empty (not detected)");
  EXPECT_EQ(errorOf([] { parseTracksCsv("time,tool,x,y\n", "a.csv", InputUnits::kPixel); }),
            "a.csv:1:1: unknown column \"time\"; expected the header t_s,tool,x,y[,z]");
  EXPECT_NE(errorOf([] { parseTracksCsv("a,b\n", "a.csv", InputUnits::kPixel); })
                .find("a.csv:1:1: not a tracks header"),
            std::string::npos);
  EXPECT_NE(errorOf([] { parseTracksCsv("t_s,tool,x,y\n", "a.csv", InputUnits::kAuto); })
                .find("--units"),
            std::string::npos);
  EXPECT_EQ(errorOf([] { parseTracksCsv("", "a.csv", InputUnits::kPixel); }),
            "a.csv: the file is empty; expected a CSV header");
  EXPECT_EQ(errorOf([] {
              parseTracksCsv("frame,t_s,tool,x_px,y_px,x_mm,y_mm,z_mm,state,confidence\n"
                             "0,0.0,left,1,2,,,,hidden,1\n", "t.csv", InputUnits::kAuto);
            }),
            "t.csv:2:19: state: expected visible, occluded or out_of_view, got \"hidden\"");
  EXPECT_NE(errorOf([] { readTracksCsv("/nonexistent/tracks.csv", InputUnits::kPixel); })
                .find("/nonexistent/tracks.csv: cannot open"),
            std::string::npos);
}

TEST(MotionTracks, Steps) {
  const auto steps = parseStepsCsv("step,t_start_s,t_end_s\ngrasp,0,12.5\ncut,12.5,30\n", "s.csv");
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_EQ(steps[1].id, "cut");
  EXPECT_DOUBLE_EQ(steps[0].t_end_s, 12.5);
  EXPECT_EQ(errorOf([] { parseStepsCsv("step,t_start_s,t_end_s\na,5,4\n", "s.csv"); }),
            "s.csv:2:5: t_end_s: must be after t_start_s");
  EXPECT_EQ(errorOf([] { parseStepsCsv("step,t_start_s,t_end_s\na,0,1\na,1,2\n", "s.csv"); }),
            "s.csv:3:1: step: \"a\" appears twice");
}

}  // namespace
}  // namespace lapar
