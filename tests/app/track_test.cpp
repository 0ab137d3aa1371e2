// `lapar track` on `lapar synth` videos: tracks.csv against the scene's exact truth, acquisition
// on a video whose first frame is not the reference picture, and clear errors for bad input.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/core.hpp>
#include <sstream>

#include "media/geometry.h"
#include "tests/support/suite_fixture.h"
#include "tests/support/test_support.h"

namespace lapar {
namespace {

using Rows = std::vector<std::vector<std::string>>;
using test::readCsv;

std::vector<std::string> lapar(std::vector<std::string> args) {
  args.insert(args.begin(), test::laparBinary().string());
  return args;
}

// One small synthetic video (pan, one instrument) with its truth and the plate picture, made
// once for the suite.
class TrackCommand : public test::SuiteFixture<TrackCommand> {
 public:
  static void SetUpSuite() {
    dir_ = test::suiteScratchDir("track_command");
    const auto r = test::runCommand(lapar(
        {"synth", "--output", video().string(), "--truth", truth().string(), "--reference",
         plate().string(), "--seconds", "2", "--size", "480x270", "--motion", "pan", "--tools",
         "1", "--seed", "3"}));
    test::require(r.exit_code == 0, "lapar synth: " + r.output);
    for (const auto& row : readCsv(truth())) {
      if (row[0] == "frame") continue;
      cv::Matx33d h;
      for (int i = 0; i < 9; ++i) h.val[i] = std::stod(row[2 + i]);
      plate_to_frame_.push_back(h);
    }
  }
  static std::filesystem::path video() { return dir_ / "synth.mp4"; }
  static std::filesystem::path truth() { return dir_ / "truth.csv"; }
  static std::filesystem::path plate() { return dir_ / "plate.png"; }
  static std::filesystem::path write(const std::string& name, const std::string& text) {
    const auto path = dir_ / name;
    std::ofstream(path) << text;
    return path;
  }
  static test::CommandResult track(const std::filesystem::path& anchors,
                                   std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"track", "--input", video().string(), "--anchors",
                                     anchors.string(), "--output", (dir_ / "tracks.csv").string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return test::runCommand(lapar(args));
  }
  static std::filesystem::path dir_;
  static std::vector<cv::Matx33d> plate_to_frame_;
};
std::filesystem::path TrackCommand::dir_;
std::vector<cv::Matx33d> TrackCommand::plate_to_frame_;

TEST_F(TrackCommand, TracksCsvAgreesWithTheTruth) {
  const auto anchors = write("anchors.json", R"({"reference_frame": 0, "anchors": [
      {"id": "centre", "point": [240, 135], "radius": 45},
      {"id": "box", "polygon": [[200, 60], [300, 60], [300, 120], [200, 120]],
       "model": "similarity"}]})");
  const auto r = track(anchors);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Rows rows = readCsv(dir_ / "tracks.csv");
  ASSERT_EQ(rows.size(), 1 + 60 * 2u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"frame", "t_s", "anchor", "status", "confidence",
                                               "x_px", "y_px"}));
  const cv::Point2d points[] = {{240, 135}, {249.5, 89.5}};  // the box's centroid
  int tracked = 0;
  std::vector<double> errors;
  for (size_t i = 1; i < rows.size(); ++i) {
    const auto& row = rows[i];
    ASSERT_EQ(row.size(), 7u) << i;
    const int frame = std::stoi(row[0]);
    EXPECT_NEAR(std::stod(row[1]), frame / 30.0, 1e-3);
    const int anchor = row[2] == "centre" ? 0 : 1;
    EXPECT_EQ(row[2], anchor == 0 ? "centre" : "box");
    if (row[3] != "tracking" && row[3] != "reacquired") {
      EXPECT_TRUE(row[5].empty() && row[6].empty()) << "a position without a pose, row " << i;
      continue;
    }
    ++tracked;
    const cv::Matx33d truth = plate_to_frame_[frame] * plate_to_frame_[0].inv();
    const cv::Point2d expected = applyHomography(truth, points[anchor]);
    errors.push_back(cv::norm(cv::Point2d(std::stod(row[5]), std::stod(row[6])) - expected));
    EXPECT_LT(errors.back(), 24.0) << "tracking but wrong: frame " << frame << " " << row[2];
  }
  EXPECT_GT(tracked, 90);
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 1.5);
  EXPECT_NE(r.output.find("centre: tracked in"), std::string::npos) << r.output;
}

TEST_F(TrackCommand, AcquiresOnAVideoWhoseFirstFrameIsNotTheReference) {
  // The anchor is marked on the plate's picture (2400 x 1800), not on any frame of the video.
  const cv::Point2d on_plate = applyHomography(plate_to_frame_[0].inv(), {240, 135});
  char json[256];
  std::snprintf(json, sizeof(json),
                R"({"anchors": [{"id": "p", "point": [%.1f, %.1f], "radius": 140}]})",
                on_plate.x, on_plate.y);
  const auto r = track(write("plate_anchors.json", json), {"--reference", plate().string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Rows rows = readCsv(dir_ / "tracks.csv");
  ASSERT_EQ(rows.size(), 61u);
  int first = -1, good = 0;
  for (size_t i = 1; i < rows.size(); ++i) {
    if (rows[i][3] != "tracking" && rows[i][3] != "reacquired") continue;
    const int frame = std::stoi(rows[i][0]);
    if (first < 0) first = frame;
    const cv::Point2d expected = applyHomography(plate_to_frame_[frame], on_plate);
    const double error =
        cv::norm(cv::Point2d(std::stod(rows[i][5]), std::stod(rows[i][6])) - expected);
    EXPECT_LT(error, 3.0) << "frame " << frame;
    ++good;
  }
  ASSERT_GE(first, 0) << "never acquired:\n" << r.output;
  EXPECT_LE(first, 2);
  EXPECT_GT(good, 50);
}

TEST_F(TrackCommand, BaselinesWriteTheSameFormat) {
  const auto anchors = write("one.json", R"({"anchors": [{"id": "a", "point": [240, 135]}]})");
  for (const char* method : {"thesis", "kcf"}) {
    const auto r = track(anchors, {"--method", method, "--frames", "10"});
    ASSERT_EQ(r.exit_code, 0) << method << r.output;
    EXPECT_EQ(readCsv(dir_ / "tracks.csv").size(), 11u) << method;
  }
  const auto r = track(anchors, {"--method", "sift"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown tracking method 'sift'"), std::string::npos) << r.output;
}

TEST_F(TrackCommand, BadAnchorFilesAreClearErrors) {
  struct Case {
    const char* json;
    const char* message;
  };
  const Case cases[] = {
      {R"({"anchors": [{"id": "a", "point": [240, 135]},)", "not valid JSON"},
      {R"({"anchors": []})", "/anchors: needs at least one anchor"},
      {R"({"anchors": [{"id": "a", "polygon": [[0, 0], [10, 10]]}]})",
       "/anchors/0/polygon: needs at least 3 points"},
      {R"({"anchors": [{"id": "a", "point": [240, 135], "model": "affine"}]})",
       "/anchors/0/model: unknown model \"affine\""},
      {R"({"anchors": [{"id": "a", "point": [240, 135]}, {"id": "b", "point": [900, 100]}]})",
       "/anchors/1: anchor 'b' lies outside the 480x270 reference frame"},
      {R"({"reference_frame": 500, "anchors": [{"id": "a", "point": [240, 135]}]})",
       "/reference_frame: 500 is past the end of"},
  };
  for (const Case& c : cases) {
    const auto path = write("bad.json", c.json);
    const auto r = track(path);
    EXPECT_EQ(r.exit_code, 1) << c.json << "\n" << r.output;
    EXPECT_NE(r.output.find(path.string() + ": " + c.message), std::string::npos)
        << "expected \"" << c.message << "\" in:\n" << r.output;
  }
  const auto r = track(dir_ / "missing.json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("missing.json: cannot read the anchors file"), std::string::npos);
}

}  // namespace
}  // namespace lapar
