// `lapar track --tips`, `lapar train-detector` and `lapar metrics` chained on a `lapar synth`
// video: the tips CSV has its header and one row per frame and instrument, metrics reads it,
// a model trained on the truth's tips loads into track, and bad input names file and line.
// Millimetres: two instruments over a textured plane seen by a known synthetic stereo rig
// (side-by-side and two streams), tips checked against their true 3D points; monocular depth
// from the shaft's width; calibration and input errors.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "media/ffmpeg/image_io.h"
#include "media/ffmpeg/video_reader.h"
#include "media/ffmpeg/video_writer.h"
#include "tests/support/suite_fixture.h"
#include "tests/support/test_support.h"
#include "tests/tracking/tool_test_scenes.h"

namespace lapar {
namespace {

using Rows = std::vector<std::vector<std::string>>;
using test::readCsv;

class TipsCommands : public test::SuiteFixture<TipsCommands> {
 public:
  static void SetUpSuite() {
    dir_ = test::suiteScratchDir("tips_commands");
    const auto r = test::runLapar({"synth", "--output", path("synth.mp4"), "--truth", path("truth.csv"),
                          "--seconds", "2", "--size", "384x288", "--tools", "2", "--seed", "5"});
    test::require(r.exit_code == 0, "lapar synth: " + r.output);
  }
  static std::string path(const std::string& name) { return (dir_ / name).string(); }
  static std::filesystem::path dir_;
};
std::filesystem::path TipsCommands::dir_;

TEST_F(TipsCommands, TrackWritesTipsThatMetricsReads) {
  const auto r = test::runLapar({"track", "--input", path("synth.mp4"), "--tips", path("tips.csv")});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Rows rows = readCsv(path("tips.csv"));
  ASSERT_FALSE(rows.empty());
  std::string header;
  for (size_t i = 0; i < rows[0].size(); ++i) header += (i ? "," : "") + rows[0][i];
  EXPECT_EQ(header, "frame,t_s,tool,x_px,y_px,x_mm,y_mm,z_mm,state,confidence");
  ASSERT_EQ(rows.size(), 1 + 60 * 2u);  // 2 s at 30 fps, left and right
  std::map<std::string, int> states;
  for (size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 10u) << "row " << i;
    EXPECT_EQ(rows[i][0], std::to_string((i - 1) / 2));
    EXPECT_EQ(rows[i][2], i % 2 ? "left" : "right");
    EXPECT_TRUE(rows[i][5].empty() && rows[i][6].empty() && rows[i][7].empty());  // no mm
    ++states[rows[i][8]];
    EXPECT_EQ(rows[i][3].empty(), rows[i][8] == "out_of_view") << "row " << i;
  }
  EXPECT_EQ(states.size(), states.count("visible") + states.count("occluded") +
                               states.count("out_of_view"));
  EXPECT_GT(states["visible"], 20);

  const auto m = test::runLapar({"metrics", "--tracks", path("tips.csv"), "--json", path("m.json")});
  ASSERT_EQ(m.exit_code, 0) << m.output;
  std::ifstream json(path("m.json"));
  const std::string text((std::istreambuf_iterator<char>(json)), {});
  EXPECT_NE(text.find("\"units\": \"px\""), std::string::npos) << text.substr(0, 200);
  EXPECT_NE(text.find("\"left\""), std::string::npos);
  EXPECT_NE(text.find("\"right\""), std::string::npos);
}

// labels.csv (frame,tool,x_px,y_px) from synth's truth: left_x_px,left_y_px,left_visible,...
void writeLabels(const std::string& truth, const std::string& labels) {
  const Rows rows = readCsv(truth);
  std::map<std::string, size_t> col;
  for (size_t i = 0; i < rows[0].size(); ++i) col[rows[0][i]] = i;
  std::ofstream out(labels);
  out << "frame,tool,x_px,y_px\n";
  for (size_t r = 1; r < rows.size(); ++r)
    for (const std::string tool : {"left", "right"})
      if (rows[r][col[tool + "_visible"]] == "1")
        out << rows[r][0] << "," << tool << "," << rows[r][col[tool + "_x_px"]] << ","
            << rows[r][col[tool + "_y_px"]] << "\n";
}

TEST_F(TipsCommands, TrainDetectorMakesAModelThatTrackLoads) {
  writeLabels(path("truth.csv"), path("labels.csv"));
  const auto t = test::runLapar({"train-detector", "--video", path("synth.mp4"), "--labels",
                        path("labels.csv"), "--output", path("model.yml"), "--frames", "0:40"});
  ASSERT_EQ(t.exit_code, 0) << t.output;
  EXPECT_NE(t.output.find("left:"), std::string::npos) << t.output;
  EXPECT_NE(t.output.find("right:"), std::string::npos) << t.output;
  const auto r = test::runLapar({"track", "--input", path("synth.mp4"), "--detector", path("model.yml"),
                        "--tips", path("trained_tips.csv")});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("hog+svm detector"), std::string::npos) << r.output;
  EXPECT_EQ(readCsv(path("trained_tips.csv")).size(), 1 + 60 * 2u);
}

TEST_F(TipsCommands, BadLabelsAndDetectorsSayWhereAndWhy) {
  std::ofstream(path("bad_labels.csv")) << "frame,tool,x_px,y_px\n0,left,10,20\n1,left,ten,20\n";
  const auto t = test::runLapar({"train-detector", "--video", path("synth.mp4"), "--labels",
                        path("bad_labels.csv"), "--output", path("bad.yml")});
  EXPECT_EQ(t.exit_code, 1);
  EXPECT_NE(t.output.find(path("bad_labels.csv") + ":3:8: x_px: expected a number"),
            std::string::npos)
      << t.output;
  std::ofstream(path("header.csv")) << "frame,x,y\n";
  const auto h = test::runLapar({"train-detector", "--video", path("synth.mp4"), "--labels",
                        path("header.csv"), "--output", path("bad.yml")});
  EXPECT_NE(h.output.find(":1:1: expected the header frame,tool,x_px,y_px"), std::string::npos)
      << h.output;
  const auto d = test::runLapar({"track", "--input", path("synth.mp4"), "--detector", "sift", "--tips",
                        path("x.csv")});
  EXPECT_EQ(d.exit_code, 2);
  EXPECT_NE(d.output.find("unknown detector 'sift'"), std::string::npos) << d.output;
  const auto n = test::runLapar({"track", "--input", path("synth.mp4")});
  EXPECT_EQ(n.exit_code, 2);
  EXPECT_NE(n.output.find("nothing to track"), std::string::npos) << n.output;
}

// ---- millimetres -------------------------------------------------------------------------

// A rig like a laparoscope's at box-trainer distances: 640x480 views, f = 500 px, a 10 mm
// baseline with a slight toe-in and row offset, mild distortion on both cameras.
struct SyntheticRig {
  cv::Matx33d k1{500, 0, 322, 0, 501, 238, 0, 0, 1}, k2{502, 0, 316, 0, 500, 243, 0, 0, 1};
  std::vector<double> d1{-0.02, 0.01, 0, 0, 0}, d2{-0.015, 0.008, 0, 0, 0};
  cv::Matx33d R;
  cv::Vec3d T{-10.0, 0.1, 0.05};
  cv::Size size{640, 480};
  SyntheticRig() { cv::Rodrigues(cv::Vec3d(0.002, -0.012, 0.001), R); }

  cv::Point2d project(const cv::Point3d& p, bool right) const {
    std::vector<cv::Point2d> out;
    cv::Mat rvec;
    cv::Rodrigues(right ? cv::Mat(R) : cv::Mat(cv::Matx33d::eye()), rvec);
    cv::projectPoints(std::vector<cv::Point3d>{p}, rvec,
                      right ? cv::Mat(T) : cv::Mat(cv::Vec3d(0, 0, 0)),
                      cv::Mat(right ? k2 : k1), right ? d2 : d1, out);
    return out.front();
  }
  void write(const std::string& path, cv::Size claimed, bool with_r = true) const {
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    fs << "image_width" << claimed.width << "image_height" << claimed.height;
    fs << "M1" << cv::Mat(k1) << "D1" << cv::Mat(d1).reshape(1, 1) << "M2" << cv::Mat(k2) << "D2"
       << cv::Mat(d2).reshape(1, 1);
    if (with_r) fs << "R" << cv::Mat(R);
    fs << "T" << cv::Mat(T);
  }
  void writeMono(const std::string& path) const {
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    fs << "image_width" << size.width << "image_height" << size.height;
    fs << "camera_matrix" << cv::Mat(k1) << "distortion_coefficients"
       << cv::Mat(d1).reshape(1, 1);
  }
};

constexpr double kShaftMm = 3.0;   // shaft diameter
constexpr double kPlaneMm = 100;   // the tissue plane's depth
constexpr int kStereoFrames = 45;

// True tip (left camera frame, mm) of each instrument at frame i, and where its shaft runs.
cv::Point3d trueTip(bool right_hand, int i) {
  const double t = i / 30.0;
  return right_hand ? cv::Point3d(12 + 5 * std::cos(t), 3 * std::sin(1.3 * t), 70 - 8 * std::cos(t))
                    : cv::Point3d(-12 + 6 * std::sin(t), 4 * std::cos(t), 62 + 10 * std::sin(0.8 * t));
}
cv::Point3d trocarOf(bool right_hand) {
  return right_hand ? cv::Point3d(90, -15, 45) : cv::Point3d(-90, 20, 40);
}

// One view: the tissue plane (the right view warped by the plane's homography), both tools.
cv::Mat renderView(const SyntheticRig& rig, const cv::Mat& plane_left, int i, bool right_view) {
  cv::Mat view;
  if (!right_view) {
    view = plane_left.clone();
  } else {
    // x_r = (R + T n^T / d) x_l for points on the plane z = d (distortion ignored on the plane).
    const cv::Matx33d h = rig.k2 *
                          (rig.R + cv::Matx31d(rig.T[0], rig.T[1], rig.T[2]) *
                                       cv::Matx13d(0, 0, 1.0 / kPlaneMm)) *
                          rig.k1.inv();
    cv::warpPerspective(plane_left, view, cv::Mat(h), rig.size, cv::INTER_LINEAR,
                        cv::BORDER_REFLECT);
  }
  for (bool hand : {false, true}) {
    const cv::Point3d tip = trueTip(hand, i);
    test::DrawnTool tool;
    tool.tip = rig.project(tip, right_view);
    // The shaft's far point, 40 % of the way to the trocar (still outside the view).
    tool.trocar = rig.project(tip + 0.6 * (trocarOf(hand) - tip), right_view);
    const double z = right_view ? (rig.R * cv::Vec3d(tip) + rig.T)[2] : tip.z;
    tool.width_px = 500 * kShaftMm / z;
    tool.jaw_px = 2.5 * tool.width_px;
    test::drawTool(view, tool);
  }
  return view;
}

class TipsMillimetres : public test::SuiteFixture<TipsMillimetres> {
 public:
  static void SetUpSuite() {
    dir_ = test::suiteScratchDir("tips_mm");
    const SyntheticRig rig;
    rig.write(path("stereo.yml"), rig.size);
    rig.write(path("stereo_800.yml"), {800, 480});
    rig.write(path("no_r.yml"), rig.size, false);
    rig.writeMono(path("mono.yml"));
    const cv::Mat plane = test::tissue(rig.size, 7);
    WriterOptions sbs{.width = 2 * rig.size.width, .height = rig.size.height,
                      .codec = VideoCodec::kFfv1, .lossless_rgb = true};
    WriterOptions one = sbs;
    one.width = rig.size.width;
    auto both = VideoWriter::open(dir_ / "sbs.mkv", sbs);
    auto left = VideoWriter::open(dir_ / "left.mkv", one);
    auto right = VideoWriter::open(dir_ / "right.mkv", one);
    auto small = VideoWriter::open(dir_ / "small.mkv", {.width = 320, .height = 240,
                                                        .codec = VideoCodec::kFfv1});
    for (int i = 0; i < kStereoFrames; ++i) {
      const cv::Mat l = renderView(rig, plane, i, false), r = renderView(rig, plane, i, true);
      cv::Mat joined;
      cv::hconcat(l, r, joined);
      const int64_t pts = i * 1000000LL / 30;
      both->write(Frame{pts, i, joined, {}});
      left->write(Frame{pts, i, l, {}});
      right->write(Frame{pts, i, r, {}});
      cv::Mat s;
      cv::resize(r, s, {320, 240});
      small->write(Frame{pts, i, s, {}});
    }
    for (auto* w : {both.get(), left.get(), right.get(), small.get()}) w->close();
  }
  static std::string path(const std::string& name) { return (dir_ / name).string(); }

  struct Errors {
    int located = 0, in_view = 0;
    std::vector<double> xy_mm, z_mm;
    double median(std::vector<double> v) const {
      std::sort(v.begin(), v.end());
      return v.empty() ? NAN : v[v.size() / 2];
    }
    double max(const std::vector<double>& v) const {
      return v.empty() ? NAN : *std::max_element(v.begin(), v.end());
    }
  };
  // Visible tips against the truth (frames after the first few, once tracks are confirmed).
  static Errors compare(const std::string& csv) {
    const Rows rows = readCsv(csv);
    EXPECT_EQ(rows.size(), 1 + kStereoFrames * 2u);
    Errors e;
    for (size_t r = 1; r < rows.size(); ++r) {
      const auto& row = rows[r];
      if (row.size() != 10 || row[8] != "visible") continue;
      ++e.in_view;
      if (row[5].empty()) continue;
      ++e.located;
      const cv::Point3d truth = trueTip(row[2] == "right", std::stoi(row[0]));
      const cv::Point3d got(std::stod(row[5]), std::stod(row[6]), std::stod(row[7]));
      e.xy_mm.push_back(std::hypot(got.x - truth.x, got.y - truth.y));
      e.z_mm.push_back(std::abs(got.z - truth.z));
    }
    std::printf("%s: %d of %d visible tips located; xy error median %.3f max %.3f mm, z error "
                "median %.3f max %.3f mm\n",
                csv.c_str(), e.located, e.in_view, e.median(e.xy_mm), e.max(e.xy_mm),
                e.median(e.z_mm), e.max(e.z_mm));
    return e;
  }
  static std::filesystem::path dir_;
};
std::filesystem::path TipsMillimetres::dir_;

// Disparity 70-90 px on the tools, 50 px on the plane; 1 px of disparity is ~0.8 mm of depth.
TEST_F(TipsMillimetres, SideBySideStereoTriangulatesTheTrackedTips) {
  const auto r = test::runLapar({"track", "--input", path("sbs.mkv"), "--stereo", "side-by-side",
                                 "--calibration", path("stereo.yml"), "--tips", path("sbs.csv")});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("millimetres (stereo)"), std::string::npos) << r.output;
  const Errors e = compare(path("sbs.csv"));
  EXPECT_GT(e.in_view, 2 * kStereoFrames - 10) << r.output;
  EXPECT_GE(e.located, e.in_view - 2) << r.output;
  // Measured: xy median 0.11, max 0.20 mm; z median 0.10, max 0.38 mm.
  EXPECT_LT(e.median(e.xy_mm), 0.4);
  EXPECT_LT(e.median(e.z_mm), 0.4);
  EXPECT_LT(e.max(e.xy_mm), 1.0);
  EXPECT_LT(e.max(e.z_mm), 1.5);
}

TEST_F(TipsMillimetres, TwoStreamsGiveTheSameMillimetres) {
  const auto r = test::runLapar({"track", "--input", path("left.mkv"), "--right",
                                 path("right.mkv"), "--calibration", path("stereo.yml"),
                                 "--tips", path("pair.csv")});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = test::runLapar({"track", "--input", path("sbs.mkv"), "--stereo", "side-by-side",
                                 "--calibration", path("stereo.yml"), "--tips", path("sbs.csv")});
  ASSERT_EQ(s.exit_code, 0) << s.output;
  EXPECT_EQ(test::readText(path("pair.csv")), test::readText(path("sbs.csv")));
}

// The shaft's apparent width at a known 3 mm diameter, filtered over the detections (measured:
// depth off by 2.2 mm median, 3.6 mm at most, at 52-78 mm; xy median 0.47 mm).
TEST_F(TipsMillimetres, MonoCalibrationUsesTheShaftWidth) {
  const auto r = test::runLapar({"track", "--input", path("left.mkv"), "--calibration",
                                 path("mono.yml"), "--marker-width-mm", "3", "--tips",
                                 path("mono.csv")});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("millimetres (mono)"), std::string::npos) << r.output;
  const Errors e = compare(path("mono.csv"));
  EXPECT_GE(e.located, e.in_view - 2) << r.output;
  EXPECT_LT(e.median(e.z_mm), 5.0);
  EXPECT_LT(e.median(e.xy_mm), 1.0);
}

// A lesson rendered over the side-by-side video: the left view is shown (and recorded) alone,
// and its tips are triangulated with the right one as `track --stereo` does, so the lesson's
// tips CSV has the true depths; a one-camera calibration or none is refused.
TEST_F(TipsMillimetres, ALessonOverTheSideBySideVideoTriangulatesItsTips) {
  const std::filesystem::path lesson = dir_ / "stereo_lesson";
  std::filesystem::create_directories(lesson);
  writePng(lesson / "reference.png", test::tissue({640, 480}, 7));
  test::writeText(lesson / "lesson.json", R"({
    "lapar_lesson": 1, "title": "Stereo", "reference_image": "reference.png",
    "instruments": [{"id": "left", "hand": "left"}, {"id": "right", "hand": "right"}],
    "overlays": [{"type": "hud", "widgets": ["path"]}],
    "steps": [{"id": "s0", "title": "First"}]})");
  const auto render = [&](const std::string& out, std::vector<std::string> extra) {
    std::vector<std::string> args = {"render",        "--lesson", lesson.string(), "--input",
                                     path("sbs.mkv"), "--output", path(out),       "--preset",
                                     "ultrafast",     "--stereo", "side-by-side"};
    args.insert(args.end(), extra.begin(), extra.end());
    return test::runLapar(args);
  };
  auto r = render("lesson_sbs.mp4", {"--calibration", path("stereo.yml")});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto shown = VideoReader::open(path("lesson_sbs.mp4"));
  EXPECT_EQ(shown->info().width, 640);
  const Errors e = compare(path("lesson_sbs_tips.csv"));
  EXPECT_GT(e.in_view, 2 * kStereoFrames - 10) << r.output;
  EXPECT_GE(e.located, e.in_view - 2) << r.output;
  EXPECT_LT(e.median(e.z_mm), 0.4);
  EXPECT_LT(e.max(e.z_mm), 1.5);
  EXPECT_NE(test::readText(path("lesson_sbs_metrics.json")).find("\"units\": \"mm\""),
            std::string::npos);

  r = render("lesson_mono.mp4", {"--calibration", path("mono.yml")});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("one camera's calibration, but --stereo needs the pair's"),
            std::string::npos)
      << r.output;
  r = render("lesson_none.mp4", {});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--stereo needs --calibration"), std::string::npos) << r.output;
}

TEST_F(TipsMillimetres, CalibrationAndInputErrorsSayWhatIsWrong) {
  const auto track = [](std::vector<std::string> extra) {
    std::vector<std::string> args{"track", "--tips", path("err.csv")};
    args.insert(args.end(), extra.begin(), extra.end());
    return test::runLapar(args);
  };
  auto r = track({"--input", path("sbs.mkv"), "--stereo", "side-by-side"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--stereo needs --calibration"), std::string::npos) << r.output;
  r = track({"--input", path("sbs.mkv"), "--stereo", "top-bottom", "--calibration",
             path("stereo.yml")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("expected side-by-side"), std::string::npos) << r.output;
  r = track({"--input", path("sbs.mkv"), "--stereo", "side-by-side", "--calibration",
             path("no_r.yml")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find(path("no_r.yml")), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("R: missing"), std::string::npos) << r.output;
  r = track({"--input", path("sbs.mkv"), "--stereo", "side-by-side", "--calibration",
             path("none.yml")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find(path("none.yml") + ": cannot open"), std::string::npos) << r.output;
  r = track({"--input", path("sbs.mkv"), "--stereo", "side-by-side", "--calibration",
             path("stereo_800.yml")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("--calibration " + path("stereo_800.yml") +
                          ": the calibration is for 800x480 images but the frames are 640x480"),
            std::string::npos)
      << r.output;
  r = track({"--input", path("left.mkv"), "--right", path("small.mkv"), "--calibration",
             path("stereo.yml")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("stereo streams differ in size"), std::string::npos) << r.output;
  r = track({"--input", path("left.mkv"), "--calibration", path("stereo.yml")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("a stereo calibration, but the input is one view"), std::string::npos)
      << r.output;
  r = track({"--input", path("left.mkv"), "--calibration", path("mono.yml")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("give --marker-width-mm"), std::string::npos) << r.output;
  r = track({"--input", path("left.mkv"), "--marker-width-mm", "3"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--marker-width-mm needs --calibration"), std::string::npos)
      << r.output;
}

}  // namespace
}  // namespace lapar
