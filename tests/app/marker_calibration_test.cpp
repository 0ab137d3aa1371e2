// `lapar calibrate marker` on a video of two instruments wearing a green and a blue band: each
// run samples one band and the tip offset into one marker file (the other entry kept), and
// `lapar track --detector FILE` then finds both tips; bad regions, frames and files are refused
// with what and where, and a file that is not a marker file is left as it was.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core/persistence.hpp>
#include <sstream>

#include "media/ffmpeg/video_writer.h"
#include "tests/support/suite_fixture.h"
#include "tests/support/test_support.h"
#include "tests/tracking/tool_test_scenes.h"
#include "tracking/tools/marker_detector.h"

namespace lapar {
namespace {

const cv::Size kSize(384, 288);
constexpr int kFrames = 4;

// Frame i's instruments: the left one moves right and down, the right one left.
test::DrawnTool leftTool(int i) {
  return test::bandedTool({140.0 + 4 * i, 130.0 + 2 * i}, {-300, 40}, {60, 190, 50});
}
test::DrawnTool rightTool(int i) {
  return test::bandedTool({260.0 - 4 * i, 150.0}, {700, 60}, {200, 90, 30});
}

// A rectangle inside the tool's band, in its middle.
std::string bandRect(const test::DrawnTool& t) {
  const cv::Point2d c = test::bandCentre(t);
  return std::to_string(cvRound(c.x) - 3) + "," + std::to_string(cvRound(c.y) - 3) + ",7,7";
}

std::string point(const cv::Point2d& p) { return std::to_string(p.x) + "," + std::to_string(p.y); }

std::string readText(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class MarkerCalibration : public test::SuiteFixture<MarkerCalibration> {
 public:
  static void SetUpSuite() {
    dir_ = test::suiteScratchDir("marker_calibration");
    auto writer = VideoWriter::open(dir_ / "bands.mkv", {.width = kSize.width,
                                                         .height = kSize.height,
                                                         .codec = VideoCodec::kFfv1,
                                                         .lossless_rgb = true});
    for (int i = 0; i < kFrames; ++i) {
      cv::Mat frame = test::tissue(kSize, 40 + i);
      test::drawTool(frame, leftTool(i));
      test::drawTool(frame, rightTool(i));
      writer->write(Frame{i * 1000000LL / 30, i, frame, {}});
    }
    writer->close();
  }
  static std::string path(const std::string& name) { return (dir_ / name).string(); }
  static test::CommandResult calibrate(const std::string& out, const std::string& tool,
                                       const std::string& band, std::vector<std::string> extra) {
    std::vector<std::string> args = {"calibrate", "marker", "--input", path("bands.mkv"), "--tool",
                                     tool,        "--band", band,      "--output",        out};
    args.insert(args.end(), extra.begin(), extra.end());
    return test::runLapar(args);
  }
  static std::filesystem::path dir_;
};
std::filesystem::path MarkerCalibration::dir_;

TEST_F(MarkerCalibration, TwoRunsMakeOneFileThatTrackFindsBothTipsWith) {
  const std::string out = path("markers.yml");
  std::filesystem::remove(out);
  auto r = calibrate(out, "left", bandRect(leftTool(1)),
                     {"--frame", "1", "--tip", point(leftTool(1).tip), "--width-mm", "5"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("wrote " + out + " (left)"), std::string::npos) << r.output;
  const MarkerColour left = readMarkerFile(out).markers.at(0);
  EXPECT_GT(left.tip_offset_widths, 0.5);  // the jaws lie beyond the band
  EXPECT_EQ(left.width_mm, 5);
  // The same settings for a lesson, in its units.
  const size_t at = r.output.find("lesson detector: ");
  ASSERT_NE(at, std::string::npos) << r.output;
  const auto lesson =
      nlohmann::json::parse(r.output.substr(at + 17, r.output.find('\n', at) - at - 17));
  EXPECT_EQ(lesson["type"], "marker");
  EXPECT_EQ(lesson["hue_deg"][0], 2 * left.hue_lo);
  EXPECT_EQ(lesson["hue_deg"][1], 2 * left.hue_hi);
  EXPECT_EQ(std::lround(lesson["saturation"][0].get<double>() * 255), left.sat_lo);
  EXPECT_NEAR(lesson["tip_offset_widths"].get<double>(), left.tip_offset_widths, 1e-4);
  EXPECT_EQ(lesson["width_mm"], 5);

  r = calibrate(out, "right", bandRect(rightTool(0)), {"--tip", point(rightTool(0).tip)});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("(left, right)"), std::string::npos) << r.output;
  const MarkerDetectorParams both = readMarkerFile(out);
  ASSERT_EQ(both.markers.size(), 2u);
  EXPECT_EQ(both.markers[0].tool, "left");
  EXPECT_EQ(both.markers[0].hue_lo, left.hue_lo);  // kept as the first run wrote it
  EXPECT_EQ(both.markers[0].tip_offset_widths, left.tip_offset_widths);
  EXPECT_EQ(both.markers[1].tool, "right");

  r = test::runLapar(
      {"track", "--input", path("bands.mkv"), "--detector", out, "--tips", path("tips.csv")});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto rows = test::readCsv(path("tips.csv"));
  ASSERT_EQ(rows.size(), 1 + 2u * kFrames);
  int checked = 0;
  for (size_t i = 1; i < rows.size(); ++i) {
    if (rows[i][8] != "visible") continue;
    const int frame = std::stoi(rows[i][0]);
    const cv::Point2d truth = rows[i][2] == "left" ? leftTool(frame).tip : rightTool(frame).tip;
    const cv::Point2d found(std::stod(rows[i][3]), std::stod(rows[i][4]));
    EXPECT_LT(cv::norm(found - truth), 2.0) << rows[i][2] << " frame " << frame;
    ++checked;
  }
  EXPECT_GE(checked, 2 * (kFrames - 2));  // tracks are shown from their second detection
}

// With a one-camera calibration, the band width the file holds gives each instrument's depth
// (left: 5 mm; right: none, so no millimetres); a file with no widths asks for one.
TEST_F(MarkerCalibration, TheFilesBandWidthGivesMonocularDepth) {
  constexpr double kFocal = 400;
  {
    cv::FileStorage fs(path("mono.yml"), cv::FileStorage::WRITE);
    fs << "image_width" << kSize.width << "image_height" << kSize.height;
    fs << "camera_matrix" << cv::Mat(cv::Matx33d(kFocal, 0, 192, 0, kFocal, 144, 0, 0, 1));
    fs << "distortion_coefficients" << cv::Mat::zeros(1, 5, CV_64F);
  }
  const std::string out = path("widths.yml");
  std::filesystem::remove(out);
  ASSERT_EQ(calibrate(out, "left", bandRect(leftTool(0)),
                      {"--tip", point(leftTool(0).tip), "--width-mm", "5"})
                .exit_code,
            0);
  ASSERT_EQ(
      calibrate(out, "right", bandRect(rightTool(0)), {"--tip", point(rightTool(0).tip)}).exit_code,
      0);
  auto r = test::runLapar({"track", "--input", path("bands.mkv"), "--detector", out,
                           "--calibration", path("mono.yml"), "--tips", path("mm.csv")});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  int left_mm = 0;
  for (const auto& row : test::readCsv(path("mm.csv"))) {
    if (row[8] != "visible") continue;
    if (row[2] == "right") {
      EXPECT_TRUE(row[7].empty()) << "right frame " << row[0];
      continue;
    }
    ASSERT_FALSE(row[7].empty()) << "left frame " << row[0];
    // The band is drawn 12 px wide (the detector measures 12-14): z = f * 5 mm / width.
    EXPECT_GT(std::stod(row[7]), kFocal * 5 / 14);
    EXPECT_LT(std::stod(row[7]), kFocal * 5 / 11);
    ++left_mm;
  }
  EXPECT_GE(left_mm, kFrames - 2);

  const std::string no_widths = path("no_widths.yml");
  std::filesystem::remove(no_widths);
  ASSERT_EQ(calibrate(no_widths, "left", bandRect(leftTool(0)), {}).exit_code, 0);
  r = test::runLapar({"track", "--input", path("bands.mkv"), "--detector", no_widths,
                      "--calibration", path("mono.yml"), "--tips", path("none.csv")});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("`lapar calibrate marker --width-mm`"), std::string::npos) << r.output;
}

TEST_F(MarkerCalibration, ARunWithoutATipKeepsTheOffsetItHad) {
  const std::string out = path("keep.yml");
  std::filesystem::remove(out);
  ASSERT_EQ(
      calibrate(out, "left", bandRect(leftTool(0)), {"--tip", point(leftTool(0).tip)}).exit_code,
      0);
  const double offset = readMarkerFile(out).markers.at(0).tip_offset_widths;
  const auto r = calibrate(out, "left", bandRect(leftTool(2)), {"--frame", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("the offset it had"), std::string::npos) << r.output;
  EXPECT_EQ(readMarkerFile(out).markers.at(0).tip_offset_widths, offset);
}

TEST_F(MarkerCalibration, BadInputSaysWhatAndWhereAndWritesNothing) {
  const std::string out = path("bad.yml");
  std::filesystem::remove(out);
  // Tissue, not a band: its colour covers far more than the rectangle.
  auto r = calibrate(out, "left", "20,250,8,8", {});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("not the band's colour alone"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));
  r = calibrate(out, "left", bandRect(leftTool(0)), {"--frame", "9"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("--frame 9 is past its end (its last frame is 3)"), std::string::npos)
      << r.output;
  r = calibrate(out, "left", "380,10,20,20", {});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("the band rectangle 380,10,20,20 is not inside the 384x288 frame"),
            std::string::npos)
      << r.output;
  r = calibrate(out, "left", "1,2,3", {});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));

  // A file there that is not a marker file is not overwritten.
  const std::string notes = path("notes.yml");
  { std::ofstream(notes) << "%YAML:1.0\n---\ndetector: trained\n"; }
  r = calibrate(notes, "left", bandRect(leftTool(0)), {});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("nothing was written"), std::string::npos) << r.output;
  EXPECT_EQ(readText(notes), "%YAML:1.0\n---\ndetector: trained\n");
}

TEST_F(MarkerCalibration, WithoutADisplayTheWindowSaysHowToDoWithoutIt) {
  const auto r = test::runCommand({"env", "-u", "DISPLAY", test::laparBinary().string(),
                                   "calibrate", "marker", "--input", path("bands.mkv"), "--tool",
                                   "left", "--output", path("nodisplay.yml")});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("--band X,Y,W,H and --tip X,Y calibrate without one"), std::string::npos)
      << r.output;
  EXPECT_FALSE(std::filesystem::exists(path("nodisplay.yml")));
}

TEST_F(MarkerCalibration, ChessboardCalibrationStillNeedsItsOptions) {
  const auto r = test::runLapar({"calibrate", "--board", "9x6", "--square-mm", "25"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--images is required"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace lapar
