// Stereo geometry on a known synthetic rig: known 3D points projected (with lens distortion)
// into both views must triangulate back, raw or rectified; rectified rows line up; the
// rectification maps agree with the point mapping; monocular depth from a projected marker.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "media/error.h"
#include "tests/support/test_support.h"
#include "tracking/stereo/stereo.h"

namespace lapar {
namespace {

// A laparoscope-like pair: 1280x1024 views, 5 mm baseline, slightly toed-in and distorted.
StereoRig syntheticRig() {
  StereoRig rig;
  rig.left.camera_matrix = {1040, 0, 630, 0, 1038, 515, 0, 0, 1};
  rig.left.distortion = {-0.12, 0.05, 0.0005, -0.0003, 0};
  rig.right.camera_matrix = {1035, 0, 650, 0, 1036, 520, 0, 0, 1};
  rig.right.distortion = {-0.10, 0.03, -0.0004, 0.0002, 0};
  rig.left.width = rig.right.width = 1280;
  rig.left.height = rig.right.height = 1024;
  cv::Rodrigues(cv::Vec3d(0.004, -0.02, 0.003), rig.R);
  rig.T = {-5.0, 0.05, 0.1};
  return rig;
}

// Points 40..200 mm in front of the left camera, inside both views.
std::vector<cv::Point3d> scenePoints() {
  cv::RNG rng(4);
  std::vector<cv::Point3d> out;
  for (int i = 0; i < 200; ++i) {
    const double z = rng.uniform(40.0, 200.0);
    out.emplace_back(rng.uniform(-0.4, 0.4) * z, rng.uniform(-0.35, 0.35) * z, z);
  }
  return out;
}

std::vector<cv::Point2d> project(const std::vector<cv::Point3d>& p, const CameraIntrinsics& cam,
                                 const cv::Matx33d& r, const cv::Vec3d& t) {
  cv::Vec3d rvec;
  cv::Rodrigues(r, rvec);
  std::vector<cv::Point2d> out;
  cv::projectPoints(p, rvec, t, cv::Mat(cam.camera_matrix), cam.distortion, out);
  return out;
}

std::vector<cv::Point2d> projectLeft(const std::vector<cv::Point3d>& p, const StereoRig& rig) {
  return project(p, rig.left, cv::Matx33d::eye(), {0, 0, 0});
}
std::vector<cv::Point2d> projectRight(const std::vector<cv::Point3d>& p, const StereoRig& rig) {
  return project(p, rig.right, rig.R, rig.T);
}

double worstError(const std::vector<cv::Point3d>& a, const std::vector<cv::Point3d>& b) {
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, cv::norm(a[i] - b[i]));
  return worst;
}

TEST(Triangulation, RawPixelsGiveBackKnownPoints) {
  const StereoRig rig = syntheticRig();
  const auto truth = scenePoints();
  const auto found = triangulate(rig, projectLeft(truth, rig), projectRight(truth, rig));
  ASSERT_EQ(found.size(), truth.size());
  EXPECT_LT(worstError(found, truth), 0.01);  // mm; exact projections
}

TEST(Triangulation, StaysSubMillimetreWithCornerNoise) {
  const StereoRig rig = syntheticRig();
  const auto truth = scenePoints();
  auto left = projectLeft(truth, rig), right = projectRight(truth, rig);
  cv::RNG rng(11);
  for (auto* v : {&left, &right})
    for (auto& p : *v) p += cv::Point2d(rng.gaussian(0.05), rng.gaussian(0.05));
  // Depth error ~ z^2 / (f B) * disparity error (0.05 * sqrt(2) px): 0.55 mm at 200 mm. Each
  // point within 4 of its own standard deviations, and the RMS sub-millimetre.
  const auto found = triangulate(rig, left, right);
  double sum_sq = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    const double z = truth[i].z, sigma = z * z / (1040 * 5.0) * 0.05 * std::sqrt(2.0);
    EXPECT_LT(cv::norm(found[i] - truth[i]), 4 * sigma + 0.01) << truth[i];
    sum_sq += std::pow(cv::norm(found[i] - truth[i]), 2);
  }
  EXPECT_LT(std::sqrt(sum_sq / truth.size()), 0.5);
}

TEST(Rectification, RowsLineUpAndRectifiedTriangulationAgrees) {
  const StereoRig rig = syntheticRig();
  const Rectification rect = computeRectification(rig, {1280, 1024});
  EXPECT_NEAR(rect.P2(0, 3) / -rect.focalPx(), rig.baselineMm(), 1e-6);
  const auto truth = scenePoints();
  const auto l = rect.rectifyLeft(projectLeft(truth, rig));
  const auto r = rect.rectifyRight(projectRight(truth, rig));
  for (size_t i = 0; i < l.size(); ++i) {
    EXPECT_NEAR(l[i].y, r[i].y, 1e-3) << i;
    EXPECT_GT(l[i].x - r[i].x, 0) << i;  // positive disparity in front of the rig
  }
  EXPECT_LT(worstError(triangulateRectified(rect, l, r), truth), 0.01);
}

// A bright dot drawn at a raw pixel must land, after remap, where rectifyLeft puts that pixel.
TEST(Rectification, MapsAgreeWithPointMapping) {
  const StereoRig rig = syntheticRig();
  const Rectification rect = computeRectification(rig, {1280, 1024});
  for (const cv::Point2d raw : {cv::Point2d(640, 512), cv::Point2d(200, 150), cv::Point2d(1100, 900)}) {
    cv::Mat left(1024, 1280, CV_8UC1, cv::Scalar(0)), right = left.clone(), lo, ro;
    cv::circle(left, cv::Point(raw * 16), 6 * 16, cv::Scalar(255), cv::FILLED, cv::LINE_AA, 4);
    rect.remap(left, right, lo, ro);
    const cv::Moments m = cv::moments(lo);
    ASSERT_GT(m.m00, 0);
    const cv::Point2d centroid(m.m10 / m.m00, m.m01 / m.m00);
    const cv::Point2d expected = rect.rectifyLeft({raw}).front();
    // Pixel centres: OpenCV's moments count pixel (0,0) at 0, its drawing and maps likewise.
    EXPECT_LT(cv::norm(centroid - expected), 0.3) << raw << " -> " << centroid << " vs " << expected;
  }
}

TEST(Rectification, SizeMustMatchTheCalibration) {
  const StereoRig rig = syntheticRig();
  try {
    computeRectification(rig, {640, 480});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("calibration is for 1280x1024 images but the frames are 640x480"),
              std::string::npos)
        << e.what();
  }
  StereoRig no_size = rig;
  no_size.left.width = no_size.left.height = 0;
  EXPECT_THROW(computeRectification(no_size, {}), Error);
  EXPECT_EQ(computeRectification(no_size, {1280, 1024}).image_size, cv::Size(1280, 1024));
  EXPECT_THROW(triangulate(rig, {{1, 2}}, {}), Error);
}

// A 4 mm marker band across the shaft at a known point: its two edges projected give its
// apparent width; depth from width must come back within 1 %, and the 3D point within 1 mm.
TEST(MonocularDepth, MarkerOfKnownWidth) {
  const StereoRig rig = syntheticRig();
  for (const cv::Point3d centre : {cv::Point3d(0, 0, 60), cv::Point3d(-20, 15, 120), cv::Point3d(30, -25, 180)}) {
    const double width_mm = 4.0;
    const auto edges = projectLeft({centre - cv::Point3d(width_mm / 2, 0, 0),
                                    centre + cv::Point3d(width_mm / 2, 0, 0), centre},
                                   rig);
    const double width_px = cv::norm(edges[1] - edges[0]);
    const auto z = depthFromWidthMm(rig.left.camera_matrix(0, 0), width_mm, width_px);
    ASSERT_TRUE(z.has_value());
    // Off-axis the marker is foreshortened and distorted: a few per cent at the image edge.
    EXPECT_NEAR(*z / centre.z, 1.0, 0.03) << centre;
    TipLocator mono(rig.left, {.marker_width_mm = width_mm});
    const auto p = mono.locate({edges[2], std::nullopt, width_px});
    ASSERT_TRUE(p.has_value());
    EXPECT_LT(cv::norm(*p - centre), 0.03 * centre.z) << *p << " vs " << centre;
  }
  EXPECT_FALSE(depthFromWidthMm(1000, 4, 0).has_value());
}

// Each instrument's own band width (a marker file's width_mm) gives its depth; one not named
// takes the common width, and with none there is no depth.
TEST(MonocularDepth, EachInstrumentsOwnBandWidth) {
  const StereoRig rig = syntheticRig();
  const double f = rig.left.camera_matrix(0, 0);
  TipLocator::Settings settings;
  settings.marker_width_mm_by_tool = {{"left", 4.0}, {"right", 6.0}};
  const cv::Point2d centre(rig.left.camera_matrix(0, 2), rig.left.camera_matrix(1, 2));
  const double width_px = f * 4.0 / 100;  // a 4 mm band at 100 mm
  for (const auto& [tool, z] : {std::pair{"left", 100.0}, {"right", 150.0}}) {
    const auto p = TipLocator(rig.left, settings).locate({centre, std::nullopt, width_px, tool});
    ASSERT_TRUE(p.has_value()) << tool;
    EXPECT_NEAR(p->z, z, 1e-6) << tool;
  }
  EXPECT_FALSE(TipLocator(rig.left, settings).locate({centre, std::nullopt, width_px, "third"}));
  settings.marker_width_mm = 2.0;
  const auto p = TipLocator(rig.left, settings).locate({centre, std::nullopt, width_px, "third"});
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->z, 50.0, 1e-6);
}

TEST(TipLocator, TriangulatesGatesAndFallsBack) {
  const StereoRig rig = syntheticRig();
  TipLocator stereo(rig, {1280, 1024}, {.marker_width_mm = 4.0});
  ASSERT_TRUE(stereo.stereo());
  const cv::Point3d tip(12, -8, 95);
  const cv::Point2d l = projectLeft({tip}, rig).front(), r = projectRight({tip}, rig).front();
  auto p = stereo.locate(l, r);
  ASSERT_TRUE(p.has_value());
  EXPECT_LT(cv::norm(*p - tip), 0.01);
  // A right-view match 10 px off the epipolar row is rejected; without a marker width: nothing.
  EXPECT_FALSE(stereo.locate(l, r + cv::Point2d(0, 10)).has_value());
  EXPECT_FALSE(stereo.locate(l).has_value());
  // With the marker's apparent width, the monocular answer.
  p = stereo.locate({l, r + cv::Point2d(0, 10), 1040 * 4.0 / 95});
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->z, 95, 1.0);
  // A match on the wrong side (negative disparity) puts the point behind the rig: rejected.
  EXPECT_FALSE(stereo.locate(l, l + (l - r)).has_value());
}

// A textured plane 100 mm in front of the left camera, seen by both views (no lens distortion,
// so the right view is the plane-induced homography of the left): a left pixel's match along its
// rectified row must land on its true right pixel, and triangulate onto the plane.
TEST(RowMatch, FindsTheRightViewPixelOnATexturedPlane) {
  StereoRig rig = syntheticRig();
  rig.left.distortion = rig.right.distortion = {};
  const double depth_mm = 100;
  const cv::Matx33d plane = cv::Matx31d(rig.T[0], rig.T[1], rig.T[2]) *
                            cv::Matx13d(0, 0, 1.0 / depth_mm);  // T n^T / d, plane z = d
  const cv::Matx33d h = rig.right.camera_matrix * (rig.R + plane) * rig.left.camera_matrix.inv();
  cv::Mat noise(1024, 1280, CV_8UC1), left, right;
  cv::RNG(5).fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(noise, left, {0, 0}, 2.0);
  cv::normalize(left, left, 0, 255, cv::NORM_MINMAX);
  cv::warpPerspective(left, right, h, left.size(), cv::INTER_CUBIC);
  TipLocator tips(rig, {1280, 1024}, {});
  int matched = 0;
  for (const cv::Point2d l : {cv::Point2d(640.3, 512.7), cv::Point2d(400, 300), cv::Point2d(900.6, 700.2)}) {
    const cv::Vec3d hr = h * cv::Vec3d(l.x, l.y, 1);
    const cv::Point2d truth(hr[0] / hr[2], hr[1] / hr[2]);
    const auto r = tips.matchRight(left, right, l);
    ASSERT_TRUE(r.has_value()) << l;
    EXPECT_LT(cv::norm(*r - truth), 0.2) << l << ": " << *r << " vs " << truth;
    const auto p = tips.locate(l, r);
    ASSERT_TRUE(p.has_value());
    EXPECT_NEAR(p->z, depth_mm, 0.5);
    ++matched;
  }
  EXPECT_EQ(matched, 3);
  // A flat patch has no match.
  const cv::Mat flat(1024, 1280, CV_8UC1, cv::Scalar(90));
  EXPECT_FALSE(tips.matchRight(flat, flat, {640, 512}).has_value());
}

TEST(TipLocator, LoadsStereoOrMonoFiles) {
  const auto dir = test::scratchDir("tip_locator_load");
  const StereoRig rig = syntheticRig();
  {
    cv::FileStorage fs((dir / "rig.yml").string(), cv::FileStorage::WRITE);
    fs << "M1" << cv::Mat(rig.left.camera_matrix) << "D1" << cv::Mat(rig.left.distortion);
    fs << "M2" << cv::Mat(rig.right.camera_matrix) << "D2" << cv::Mat(rig.right.distortion);
    fs << "R" << cv::Mat(rig.R) << "T" << cv::Mat(rig.T);
    cv::FileStorage mono((dir / "mono.yml").string(), cv::FileStorage::WRITE);
    mono << "camera_matrix" << cv::Mat(rig.left.camera_matrix);
  }
  const TipLocator s = TipLocator::load(dir / "rig.yml", {1280, 1024}, {});
  EXPECT_TRUE(s.stereo());
  const cv::Point3d tip(-5, 4, 70);
  const auto p = s.locate(projectLeft({tip}, rig).front(), projectRight({tip}, rig).front());
  ASSERT_TRUE(p.has_value());
  EXPECT_LT(cv::norm(*p - tip), 0.01);
  EXPECT_FALSE(TipLocator::load(dir / "mono.yml", {1280, 1024}, {}).stereo());
}

}  // namespace
}  // namespace lapar
