// A 3D model's plane from its anchor's homography: a known tilted plate seen by a known camera
// must come back as that plate's pose.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "lesson/player/model_placement.h"

namespace lapar {
namespace {

TEST(ModelPlacement, HomographyOfATiltedPlateGivesItsPose) {
  const cv::Size reference(1280, 720), frame(1920, 1080);
  const cv::Matx33d k = intrinsicsFromFov(frame, 70);
  // The plate 30 degrees about x and 10 about y, 140 mm away, shifted.
  cv::Matx33d r;
  cv::Rodrigues(cv::Vec3d(0.52, 0.17, 0.05), r);
  const cv::Vec3d t(12, -8, 140);
  // Plane mm -> frame: K [r1 r2 t]; plane mm -> reference pixels as model_placement defines.
  const cv::Matx33d plane_to_frame =
      k * cv::Matx33d(r(0, 0), r(0, 1), t[0], r(1, 0), r(1, 1), t[1], r(2, 0), r(2, 1), t[2]);
  const cv::Point2d o = referenceToPlaneMm({0, 0}, k, reference, frame);
  const cv::Point2d e = referenceToPlaneMm({1, 1}, k, reference, frame);
  const cv::Matx33d reference_to_plane(e.x - o.x, 0, o.x, 0, e.y - o.y, o.y, 0, 0, 1);
  const cv::Matx33d reference_to_frame = plane_to_frame * reference_to_plane;

  const auto pose = planeToCamera(2.5 * reference_to_frame, k, reference, frame);  // any scale
  ASSERT_TRUE(pose);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_NEAR((*pose)(i, j), r(i, j), 1e-6) << i << "," << j;
    EXPECT_NEAR((*pose)(i, 3), t[i], 1e-6);
  }
  EXPECT_FALSE(planeToCamera(cv::Matx33d::zeros(), k, reference, frame));
}

TEST(ModelPlacement, ModelsStandOnThePlaneInMillimetres) {
  const cv::Size size(640, 360);
  const cv::Matx33d k = intrinsicsFromFov(size);
  const auto plane = planeToCamera(cv::Matx33d::eye(), k, size, size);
  ASSERT_TRUE(plane);
  Model3dOverlay m;
  m.at = {k(0, 2), k(1, 2)};  // the image centre: straight ahead
  m.scale = 0.5;
  const cv::Matx44f pose = modelOnPlane(m, *plane, k, size, size);
  const cv::Vec4f top = pose * cv::Vec4f(0, 0.02f, 0, 1);  // 2 cm up the model
  EXPECT_NEAR(top[0], 0, 1e-3);
  EXPECT_NEAR(top[2], kReferenceDepthMm - 10, 1e-3) << "0.02 m x 1000 x 0.5 towards the camera";
}

cv::Point2d project(const cv::Matx33d& k, const cv::Vec4f& p) {
  const cv::Vec3d q = k * cv::Vec3d(p[0], p[1], p[2]);
  return {q[0] / q[2], q[1] / q[2]};
}

TEST(ModelPlacement, ModelsOnAToolStandAtItsTipAlongItsShaft) {
  const cv::Size size(1280, 720);
  const cv::Matx33d k = intrinsicsFromFov(size);
  Model3dOverlay m;
  m.tool = "right";
  m.depth_mm = 80;
  m.elevation_deg = 30;
  const cv::Point2d tip(500, 400), from(1279, 0);
  const cv::Matx44f pose = modelOnTool(m, tip, std::nullopt, from, k);
  const cv::Vec4f origin = pose * cv::Vec4f(0, 0, 0, 1);
  EXPECT_NEAR(origin[2], 80, 1e-3) << "at the assumed depth";
  const cv::Point2d at = project(k, origin);
  EXPECT_NEAR(at.x, tip.x, 1e-3);
  EXPECT_NEAR(at.y, tip.y, 1e-3);
  // 1 cm up the shaft (+z, metres): towards the camera by sin 30 degrees, and on the screen
  // towards where the shaft comes from.
  const cv::Vec4f up_shaft = pose * cv::Vec4f(0, 0, 0.01f, 1);
  EXPECT_NEAR(origin[2] - up_shaft[2], 10 * std::sin(CV_PI / 6), 1e-3);
  const cv::Point2d along = project(k, up_shaft) - tip, wanted = from - tip;
  EXPECT_GT(along.dot(wanted) / cv::norm(along) / cv::norm(wanted), 0.99);
  // Its +y (an instrument's hinge axis) leans towards the camera; the axes stay orthonormal.
  const cv::Vec4f y = pose * cv::Vec4f(0, 1, 0, 0), x = pose * cv::Vec4f(1, 0, 0, 0);
  EXPECT_LT(y[2], 0);
  EXPECT_NEAR(cv::norm(cv::Vec3f(x[0], x[1], x[2])), 1000, 1e-2);
  EXPECT_NEAR(x[0] * y[0] + x[1] * y[1] + x[2] * y[2], 0, 1e-2);
  // A calibrated tip is used as it is, in the camera frame.
  const cv::Vec4f measured = modelOnTool(m, tip, cv::Point3d(5, -3, 120), from, k) * cv::Vec4f(0, 0, 0, 1);
  EXPECT_NEAR(measured[0], 5, 1e-4);
  EXPECT_NEAR(measured[1], -3, 1e-4);
  EXPECT_NEAR(measured[2], 120, 1e-4);
  // A degenerate direction (shaft_from on the tip) still gives a pose.
  const cv::Matx44f same = modelOnTool(m, tip, std::nullopt, tip, k);
  EXPECT_TRUE(cv::checkRange(cv::Mat(same)));
}

}  // namespace
}  // namespace lapar
