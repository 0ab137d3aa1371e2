// `lapar calibrate` on Debian opencv-doc's chessboards: mono and stereo files that load and
// agree with OpenCV's own results, skipped images listed, exit codes 0 / 1 / 2.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/support/test_support.h"
#include "tracking/stereo/calibration.h"

namespace lapar {
namespace {

std::vector<std::string> lapar(std::vector<std::string> args) {
  args.insert(args.begin(), test::laparBinary().string());
  return args;
}

std::string samples(const std::string& pattern) { return (test::opencvSampleDir() / pattern).string(); }

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(CalibrateCommand, MonoWritesALoadableCalibration) {
  const auto dir = test::scratchDir("calibrate_mono");
  const auto out = dir / "camera.yml";
  const auto r = test::runCommand(lapar({"calibrate", "--images", samples("left[0-9][0-9].jpg"),
                                         "--board", "9x6", "--square-mm", "25", "--output",
                                         out.string()}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(has(r.output, "board found in 13 of 13 images")) << r.output;
  EXPECT_TRUE(has(r.output, "camera: 13 views, RMS 0.")) << r.output;
  const CameraIntrinsics cam = loadCameraCalibration(out);
  cv::FileStorage ref(samples("left_intrinsics.yml"), cv::FileStorage::READ);
  cv::Mat k;
  ref["camera_matrix"] >> k;
  EXPECT_NEAR(cam.camera_matrix(0, 0) / k.at<double>(0, 0), 1.0, 0.01);  // as calibration_test
  EXPECT_EQ(cam.width, 640);
}

TEST(CalibrateCommand, StereoPairListsTheImageWithoutABoard) {
  const auto dir = test::scratchDir("calibrate_stereo");
  // Copies of the pairs plus one pair whose left image has no board.
  for (const auto& side : {"left", "right"})
    for (int i : {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14}) {
      char name[32];
      std::snprintf(name, sizeof name, "%s%02d.jpg", side, i);
      std::filesystem::copy_file(test::opencvSampleDir() / name, dir / name);
    }
  cv::Mat blank(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  cv::imwrite((dir / "left15.jpg").string(), blank);
  std::filesystem::copy_file(test::opencvSampleDir() / "right01.jpg", dir / "right15.jpg");
  const auto out = dir / "stereo.yml";
  const auto r = test::runCommand(lapar({"calibrate", "--images", (dir / "left*.jpg").string(),
                                         "--right", (dir / "right*.jpg").string(), "--board",
                                         "9x6", "--square-mm", "25", "-o", out.string()}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(has(r.output, "board found in 13 of 14 pairs")) << r.output;
  EXPECT_TRUE(has(r.output, "skipped: " + (dir / "left15.jpg").string() +
                                ": no 9x6 chessboard (inner corners) found (pair skipped)"))
      << r.output;
  EXPECT_TRUE(has(r.output, "baseline 83.")) << r.output;
  const StereoRig rig = loadStereoCalibration(out);
  EXPECT_NEAR(rig.baselineMm(), 83.3, 0.8);  // calibration_test: OpenCV's procedure, 1 %
}

TEST(CalibrateCommand, NoBoardFoundIsARuntimeError) {
  const auto dir = test::scratchDir("calibrate_wrong_board");
  // A 10x7 board of inner corners is not what these images show.
  const auto r = test::runCommand(lapar({"calibrate", "--images", samples("left0[1-4].jpg"),
                                         "--board", "10x7", "--square-mm", "25", "--output",
                                         (dir / "c.yml").string()}));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(has(r.output, "no 10x7 chessboard")) << r.output;
  EXPECT_TRUE(has(r.output, "at least 3 images, found it in 0")) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "c.yml"));
}

TEST(CalibrateCommand, UsageErrorsExitTwo) {
  const auto dir = test::scratchDir("calibrate_usage");
  const std::string out = (dir / "c.yml").string();
  auto run = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {"calibrate", "--output", out};
    args.insert(args.end(), extra.begin(), extra.end());
    return test::runCommand(lapar(args));
  };
  auto r = run({"--images", samples("left0*.jpg"), "--board", "9by6", "--square-mm", "25"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "--board '9by6': expected inner corners")) << r.output;
  r = run({"--images", (dir / "none*.jpg").string(), "--board", "9x6", "--square-mm", "25"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "matches no file")) << r.output;
  r = run({"--images", samples("left0*.jpg"), "--right", samples("right1*.jpg"), "--board", "9x6",
           "--square-mm", "25"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "9 left images but 4 right images")) << r.output;
  r = run({"--images", samples("left0*.jpg"), "--board", "9x6", "--square-mm", "0"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = run({"--images", samples("left0*.jpg"), "--board", "9x6"});  // --square-mm missing
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

}  // namespace
}  // namespace lapar
