// A lesson rendered with a one-camera calibration: the instruments' marker bands, sampled with
// `lapar calibrate marker --width-mm` and pasted into the lesson as it prints them, give each
// tip its depth, so the tips CSV has millimetres and the metrics and report are in mm, scaled
// from the pixels by the band's width over its apparent width. Without widths, with a
// calibration for another size or without a lesson, the command says what to give.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgproc.hpp>

#include "media/ffmpeg/image_io.h"
#include "media/ffmpeg/video_writer.h"
#include "tests/support/suite_fixture.h"
#include "tests/support/test_support.h"
#include "tests/tracking/tool_test_scenes.h"

namespace lapar {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;

const cv::Size kSize(384, 288);
constexpr int kFrames = 16;
constexpr double kFocal = 400;
constexpr double kBandMm = 5;

// The left instrument moves 4 px right and 2 px down a frame; the right one stays.
test::DrawnTool leftTool(int i) {
  return test::bandedTool({120.0 + 4 * i, 120.0 + 2 * i}, {-300, 40}, {60, 190, 50});
}
test::DrawnTool rightTool() { return test::bandedTool({270, 160}, {700, 60}, {200, 90, 30}); }

std::string point(const cv::Point2d& p) { return std::to_string(p.x) + "," + std::to_string(p.y); }
std::string bandRect(const test::DrawnTool& t) {
  const cv::Point2d c = test::bandCentre(t);
  return std::to_string(cvRound(c.x) - 3) + "," + std::to_string(cvRound(c.y) - 3) + ",7,7";
}

class LessonDepth : public test::SuiteFixture<LessonDepth> {
 public:
  static void SetUpSuite() {
    dir_ = test::suiteScratchDir("lesson_depth");
    fs::create_directories(dir_ / "lesson");
    // The same scene 4x larger: tracked at half its size (TrackingViews).
    const cv::Size big = kSize * 4;
    auto writer = openVideo("bands.mkv", kSize), big_writer = openVideo("bands_big.mkv", big);
    for (int i = 0; i < kFrames; ++i) {
      cv::Mat frame = test::tissue(kSize, 7), large;
      if (i == 0) writePng(dir_ / "lesson" / "reference.png", frame);
      test::drawTool(frame, leftTool(i));
      test::drawTool(frame, rightTool());
      writer->write(Frame{i * 1000000LL / 15, i, frame, {}});
      cv::resize(frame, large, big, 0, 0, cv::INTER_CUBIC);
      big_writer->write(Frame{i * 1000000LL / 15, i, large, {}});
    }
    writer->close();
    big_writer->close();
    writeCamera("mono.yml", kSize, kFocal);
    writeCamera("mono_big.yml", big, 4 * kFocal);
    writeCamera("mono_720p.yml", {1280, 720}, kFocal);
    const json left = markerDetector("left", leftTool(0), true);
    const json right = markerDetector("right", rightTool(), false);
    writeLesson("lesson", left, right);
    json no_widths = left;
    no_widths.erase("width_mm");
    writeLesson("no_widths", no_widths, right);
  }

  static std::string path(const std::string& name) { return (dir_ / name).string(); }
  static test::CommandResult render(const std::string& lesson, const std::string& out,
                                    std::vector<std::string> extra,
                                    const std::string& input = "bands.mkv") {
    std::vector<std::string> args = {"render",   "--lesson", path(lesson), "--input",  path(input),
                                     "--output", path(out),  "--preset",   "ultrafast"};
    args.insert(args.end(), extra.begin(), extra.end());
    return test::runLapar(args);
  }

 private:
  static std::unique_ptr<VideoWriter> openVideo(const std::string& name, cv::Size size) {
    return VideoWriter::open(dir_ / name, {.width = size.width,
                                           .height = size.height,
                                           .codec = VideoCodec::kFfv1,
                                           .lossless_rgb = true});
  }
  static void writeCamera(const std::string& name, cv::Size size, double focal) {
    cv::FileStorage fs(path(name), cv::FileStorage::WRITE);
    fs << "image_width" << size.width << "image_height" << size.height;
    fs << "camera_matrix"
       << cv::Mat(cv::Matx33d(focal, 0, size.width / 2.0, 0, focal, size.height / 2.0, 0, 0, 1));
    fs << "distortion_coefficients" << cv::Mat::zeros(1, 5, CV_64F);
  }
  // The detector line `lapar calibrate marker` prints for the tool's band.
  static json markerDetector(const std::string& tool, const test::DrawnTool& t, bool width) {
    std::vector<std::string> args = {"calibrate",       "marker",    "--input",
                                     path("bands.mkv"), "--tool",    tool,
                                     "--band",          bandRect(t), "--tip",
                                     point(t.tip),      "--output",  path(tool + "_markers.yml")};
    if (width) args.insert(args.end(), {"--width-mm", std::to_string(kBandMm)});
    const auto r = test::runLapar(args);
    test::require(r.exit_code == 0, "lapar calibrate marker: " + r.output);
    const size_t at = r.output.find("lesson detector: ") + 17;
    return json::parse(r.output.substr(at, r.output.find('\n', at) - at));
  }
  static void writeLesson(const std::string& name, const json& left, const json& right) {
    fs::create_directories(dir_ / name);
    if (name != "lesson")
      fs::copy_file(dir_ / "lesson" / "reference.png", dir_ / name / "reference.png",
                    fs::copy_options::overwrite_existing);
    json lesson = {
        {"lapar_lesson", 1},
        {"title", "Depth"},
        {"reference_image", "reference.png"},
        {"instruments",
         {{{"id", "grasper"}, {"hand", "left"}, {"detector", left}},
          {{"id", "scissors"}, {"hand", "right"}, {"detector", right}}}},
        {"overlays", {{{"type", "hud"}, {"widgets", {"path", "speed"}}}}},
        {"steps",
         {{{"id", "move"}, {"title", "Move"}, {"advance", {{"type", "key"}, {"key", "n"}}}}}}};
    test::writeText(dir_ / name / "lesson.json", lesson.dump(2));
  }

 protected:
  static fs::path dir_;
};
fs::path LessonDepth::dir_;

// The grasper's depths, in frame order.
std::vector<double> grasperDepths(const std::string& tips_csv) {
  std::vector<double> z;
  for (const auto& row : test::readCsv(tips_csv))
    if (row[2] == "grasper" && row[8] == "visible" && !row[7].empty())
      z.push_back(std::stod(row[7]));
  return z;
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double pathLength(const std::string& metrics_json, const std::string& tool) {
  const json j = json::parse(test::readText(metrics_json));
  return j["tools"][tool]["path_length"].get<double>();
}

TEST_F(LessonDepth, TheBandsWidthGivesTheTipsAndMetricsInMillimetres) {
  auto r = render("lesson", "px.mp4", {});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = render("lesson", "mm.mp4", {"--calibration", path("mono.yml")});
  ASSERT_EQ(r.exit_code, 0) << r.output;

  int located = 0;
  for (const auto& row : test::readCsv(path("mm_tips.csv"))) {
    if (row[8] != "visible") continue;
    if (row[2] == "scissors") {  // its lesson detector has no band width
      EXPECT_TRUE(row[7].empty()) << "scissors frame " << row[0];
      continue;
    }
    ASSERT_FALSE(row[7].empty()) << "grasper frame " << row[0];
    // The band is drawn 12 px wide (the detector measures 12-14): z = f * 5 mm / width.
    EXPECT_GT(std::stod(row[7]), kFocal * kBandMm / 14) << "frame " << row[0];
    EXPECT_LT(std::stod(row[7]), kFocal * kBandMm / 11) << "frame " << row[0];
    ++located;
  }
  EXPECT_GE(located, kFrames - 2);

  const json mm = json::parse(test::readText(path("mm_metrics.json")));
  EXPECT_EQ(mm["units"], "mm");
  EXPECT_EQ(mm["metric_units"]["path_length"], "mm");
  EXPECT_EQ(json::parse(test::readText(path("px_metrics.json")))["units"], "px");
  // The same motion, a millimetre being (apparent band width / 5 mm) pixels at that depth;
  // what is left of the depth's jitter (the width's, smoothed) adds up to a fifth.
  const double ratio = pathLength(path("mm_metrics.json"), "grasper") /
                       pathLength(path("px_metrics.json"), "grasper");
  EXPECT_GT(ratio, kBandMm / 14) << r.output;
  EXPECT_LT(ratio, 1.2 * kBandMm / 11) << r.output;
  EXPECT_THAT(test::readText(path("mm_report.html")), HasSubstr("mm"));
}

// Frames wider than 1280 px are tracked at a fraction of their size: the calibration, for the
// frames, is scaled to it, so the 4x larger picture of the same scene gives the same depths.
TEST_F(LessonDepth, FramesTrackedSmallerKeepTheirDepth) {
  auto r = render("lesson", "small.mp4", {"--calibration", path("mono.yml")});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = render("lesson", "big.mp4", {"--calibration", path("mono_big.yml")}, "bands_big.mkv");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<double> small = grasperDepths(path("small_tips.csv"));
  const std::vector<double> big = grasperDepths(path("big_tips.csv"));
  ASSERT_GE(small.size(), static_cast<size_t>(kFrames - 2));
  ASSERT_GE(big.size(), static_cast<size_t>(kFrames - 2));
  EXPECT_NEAR(median(big), median(small), 0.05 * median(small));
}

TEST_F(LessonDepth, WhatIsMissingIsSaidAndNothingIsWritten) {
  auto r = render("no_widths", "none.mp4", {"--calibration", path("mono.yml")});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("\"width_mm\""));
  EXPECT_THAT(r.output, HasSubstr("--marker-width-mm"));
  EXPECT_FALSE(fs::exists(path("none_tips.csv")));

  r = render("no_widths", "common.mp4",
             {"--calibration", path("mono.yml"), "--marker-width-mm", "5"});
  EXPECT_EQ(r.exit_code, 0) << r.output;

  r = render("lesson", "size.mp4", {"--calibration", path("mono_720p.yml")});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("1280x720 images but the frames are 384x288"));
  EXPECT_FALSE(fs::exists(path("size_tips.csv")));

  r = test::runLapar({"render", "--input", path("bands.mkv"), "--output", path("plain.mp4"),
                      "--calibration", path("mono.yml")});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("need --lesson"));
}

}  // namespace
}  // namespace lapar
