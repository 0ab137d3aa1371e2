// StereoTips on one synthetic stereo pair: two instruments over a textured plane seen by a
// known rig; the tracked tips get millimetres from the right view's detections (within 1 mm of
// the truth), from row correlation without a right detector, and from the shaft's width with
// one camera.
#include "tracking/stereo/stereo_tips.h"

#include <gtest/gtest.h>

#include <map>
#include <numeric>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/tracking/tool_test_scenes.h"
#include "tracking/tools/shaft_detector.h"

namespace lapar {
namespace {

struct Scene {
  StereoRig rig;
  cv::Mat left, right;
  std::map<std::string, cv::Point3d> tips;  // true tips, left camera frame (mm)
};

cv::Point2d project(const StereoRig& rig, const cv::Point3d& p, bool right) {
  std::vector<cv::Point2d> out;
  cv::Mat rvec;
  cv::Rodrigues(right ? cv::Mat(rig.R) : cv::Mat(cv::Matx33d::eye()), rvec);
  const CameraIntrinsics& cam = right ? rig.right : rig.left;
  cv::projectPoints(std::vector<cv::Point3d>{p}, rvec,
                    right ? cv::Mat(rig.T) : cv::Mat(cv::Vec3d(0, 0, 0)),
                    cv::Mat(cam.camera_matrix), cam.distortion, out);
  return out.front();
}

Scene scene() {
  Scene s;
  s.rig.left.camera_matrix = {500, 0, 322, 0, 501, 238, 0, 0, 1};
  s.rig.right.camera_matrix = {502, 0, 316, 0, 500, 243, 0, 0, 1};
  s.rig.left.distortion = {-0.02, 0.01, 0, 0, 0};
  s.rig.right.distortion = {-0.015, 0.008, 0, 0, 0};
  s.rig.left.width = s.rig.right.width = 640;
  s.rig.left.height = s.rig.right.height = 480;
  cv::Rodrigues(cv::Vec3d(0.002, -0.012, 0.001), s.rig.R);
  s.rig.T = {-10.0, 0.1, 0.05};
  const double plane_mm = 100;
  s.left = test::tissue({640, 480}, 7);
  const cv::Matx33d h = s.rig.right.camera_matrix *
                        (s.rig.R + cv::Matx31d(s.rig.T[0], s.rig.T[1], s.rig.T[2]) *
                                       cv::Matx13d(0, 0, 1.0 / plane_mm)) *
                        s.rig.left.camera_matrix.inv();
  cv::warpPerspective(s.left, s.right, cv::Mat(h), s.left.size(), cv::INTER_LINEAR,
                      cv::BORDER_REFLECT);
  s.tips = {{"left", {-10, 3, 64}}, {"right", {14, -2, 72}}};
  const std::map<std::string, cv::Point3d> trocars = {{"left", {-90, 20, 40}},
                                                      {"right", {90, -15, 45}}};
  for (bool right_view : {false, true})
    for (const auto& [id, tip] : s.tips) {
      test::DrawnTool tool;
      tool.tip = project(s.rig, tip, right_view);
      tool.trocar = project(s.rig, tip + 0.6 * (trocars.at(id) - tip), right_view);
      const double z = right_view ? (s.rig.R * cv::Vec3d(tip) + s.rig.T)[2] : tip.z;
      tool.width_px = 500 * 3.0 / z;
      tool.jaw_px = 2.5 * tool.width_px;
      test::drawTool(right_view ? s.right : s.left, tool);
    }
  return s;
}

std::vector<ToolState> track(ToolTracker& tracker, const Scene& s) {
  std::vector<ToolState> states;
  for (int i = 0; i < 3; ++i) states = tracker.update(s.left, i * 33333);  // confirm the tracks
  return states;
}

TEST(StereoTips, TheRightViewsDetectionsGiveMillimetres) {
  const Scene s = scene();
  ToolTracker tracker(std::make_unique<ShaftDetector>());
  std::vector<ToolState> states = track(tracker, s);
  StereoTips mm(TipLocator(s.rig, {640, 480}, {}), std::make_unique<ShaftDetector>());
  mm.locate(states, tracker, s.left, s.right);
  EXPECT_EQ(mm.stats().located_stereo, 2);
  for (const ToolState& t : states) {
    ASSERT_TRUE(t.tip_mm) << t.id;
    const cv::Point3d truth = s.tips.at(t.id);
    EXPECT_LT(cv::norm(*t.tip_mm - truth), 1.0) << t.id << ": " << *t.tip_mm << " vs " << truth;
    // The point projects onto the exported tip.
    EXPECT_LT(cv::norm(project(s.rig, *t.tip_mm, false) - t.tip_px), 0.05) << t.id;
  }
}

TEST(StereoTips, RowCorrelationWithoutARightDetector) {
  const Scene s = scene();
  ToolTracker tracker(std::make_unique<ShaftDetector>());
  std::vector<ToolState> states = track(tracker, s);
  StereoTips mm(TipLocator(s.rig, {640, 480}, {}), nullptr);
  mm.locate(states, tracker, s.left, s.right);
  EXPECT_EQ(mm.stats().located_stereo, 0);
  EXPECT_EQ(mm.stats().located_ncc + mm.stats().unlocated, 2);
  for (const ToolState& t : states)
    if (t.tip_mm) {
      EXPECT_GT(t.tip_mm->z, 0) << t.id;
    }
}

TEST(StereoTips, OneCameraUsesTheShaftsWidth) {
  const Scene s = scene();
  ToolTracker tracker(std::make_unique<ShaftDetector>());
  std::vector<ToolState> states = track(tracker, s);
  StereoTips mm(TipLocator(s.rig.left, {.marker_width_mm = 3.0}), nullptr);
  mm.locate(states, tracker, s.left, cv::Mat());
  EXPECT_EQ(mm.stats().located_mono, 2);
  for (const ToolState& t : states) {
    ASSERT_TRUE(t.tip_mm) << t.id;
    EXPECT_NEAR(t.tip_mm->z, s.tips.at(t.id).z, 0.1 * s.tips.at(t.id).z) << t.id;
  }
  // Out of view: no millimetres.
  states[0].visibility = ToolVisibility::kOutOfView;
  mm.locate(states, tracker, s.left, cv::Mat());
  EXPECT_FALSE(states[0].tip_mm);
}

// One camera: a shaft drifting by fractions of a pixel at a fixed depth has an apparent width
// that jitters with its edges on the pixel grid; the filter over its detections keeps
// the depth steadier than each frame's width would, and follows the shaft when it moves away.
TEST(StereoTips, OneCamerasDepthFromTheWidthIsSmoothedOverItsDetections) {
  CameraIntrinsics camera;
  camera.camera_matrix = {500, 0, 320, 0, 500, 240, 0, 0, 1};
  camera.width = 640, camera.height = 480;
  const cv::Mat plate = test::tissue({640, 480}, 3);
  ToolTracker tracker(std::make_unique<ShaftDetector>());
  StereoTips smoothed(TipLocator(camera, {.marker_width_mm = 5.0}), nullptr);
  StereoTips each(TipLocator(camera, {.marker_width_mm = 5.0}), nullptr, {.width_smoothing = 1});
  std::vector<double> z_smoothed, z_each;
  constexpr int kSteady = 40, kAway = 25;
  for (int i = 0; i < kSteady + kAway; ++i) {
    test::DrawnTool tool;
    tool.tip = {300 + 0.37 * i, 250 + 0.23 * i};
    tool.trocar = tool.tip + cv::Point2d(-700, -260);
    tool.width_px = i < kSteady ? 12 : 10;  // then 500 * 5 / 10 = 250 mm away
    tool.jaw_px = 2.5 * tool.width_px;
    cv::Mat frame = plate.clone();
    test::drawTool(frame, tool);
    std::vector<ToolState> states = tracker.update(frame, i * 40000LL);
    std::vector<ToolState> again = states;
    smoothed.locate(states, tracker, frame, cv::Mat());
    each.locate(again, tracker, frame, cv::Mat());
    for (size_t k = 0; k < states.size(); ++k) {
      if (!states[k].tip_mm || !again[k].tip_mm) continue;
      z_smoothed.push_back(states[k].tip_mm->z);
      z_each.push_back(again[k].tip_mm->z);
    }
  }
  ASSERT_GE(z_smoothed.size(), static_cast<size_t>(kSteady + kAway - 4));
  const auto spread = [](const std::vector<double>& z, size_t from, size_t to) {
    cv::Scalar mean, sd;
    cv::meanStdDev(std::vector<double>(z.begin() + from, z.begin() + to), mean, sd);
    return sd[0];
  };
  const size_t steady_end = kSteady - 3;
  EXPECT_LT(spread(z_smoothed, 8, steady_end), 0.6 * spread(z_each, 8, steady_end));
  EXPECT_GT(spread(z_each, 8, steady_end), 0.5);  // the jitter it is for is there
  // A quarter of a second after the move, where the shaft's own widths put it (it reads the
  // 10 px shaft 10-11 px wide).
  const size_t n = z_each.size();
  const double after = std::accumulate(z_each.end() - 10, z_each.end(), 0.0) / 10;
  EXPECT_NEAR(z_smoothed[n - 1], after, 0.04 * after);
  EXPECT_NEAR(after, 250, 0.12 * 250);
}

}  // namespace
}  // namespace lapar
