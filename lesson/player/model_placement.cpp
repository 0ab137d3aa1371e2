#include "lesson/player/model_placement.h"

#include <cmath>

#include <opencv2/core.hpp>

namespace lapar {
namespace {

// The reference picture's camera: the frame's, scaled to the reference size.
cv::Matx33d referenceCamera(const cv::Matx33d& k, cv::Size reference, cv::Size frame) {
  const double sx = static_cast<double>(reference.width) / frame.width;
  const double sy = static_cast<double>(reference.height) / frame.height;
  return {k(0, 0) * sx, 0, (k(0, 2) + 0.5) * sx - 0.5, 0, k(1, 1) * sy, (k(1, 2) + 0.5) * sy - 0.5,
          0, 0, 1};
}

cv::Matx44d rotationXyz(const cv::Vec3d& deg) {
  const double a = deg[0] * CV_PI / 180, b = deg[1] * CV_PI / 180, c = deg[2] * CV_PI / 180;
  const cv::Matx33d rx(1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a));
  const cv::Matx33d ry(std::cos(b), 0, std::sin(b), 0, 1, 0, -std::sin(b), 0, std::cos(b));
  const cv::Matx33d rz(std::cos(c), -std::sin(c), 0, std::sin(c), std::cos(c), 0, 0, 0, 1);
  const cv::Matx33d r = rz * ry * rx;
  cv::Matx44d m = cv::Matx44d::eye();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = r(i, j);
  return m;
}

}  // namespace

cv::Matx33d intrinsicsFromFov(cv::Size size, double fov_deg) {
  const double f = 0.5 * size.width / std::tan(0.5 * fov_deg * CV_PI / 180.0);
  return {f, 0, (size.width - 1) / 2.0, 0, f, (size.height - 1) / 2.0, 0, 0, 1};
}

cv::Point2d referenceToPlaneMm(const cv::Point2d& p, const cv::Matx33d& k, cv::Size reference,
                               cv::Size frame, double depth_mm) {
  const cv::Matx33d kr = referenceCamera(k, reference, frame);
  return {(p.x - kr(0, 2)) * depth_mm / kr(0, 0), (p.y - kr(1, 2)) * depth_mm / kr(1, 1)};
}

std::optional<cv::Matx44d> planeToCamera(const cv::Matx33d& reference_to_frame,
                                         const cv::Matx33d& k, cv::Size reference, cv::Size frame,
                                         double depth_mm) {
  const cv::Matx33d kr = referenceCamera(k, reference, frame);
  // Plane mm -> reference pixels, then on to the frame: K [r1 r2 t] up to scale.
  const cv::Matx33d plane_to_reference(kr(0, 0) / depth_mm, 0, kr(0, 2), 0, kr(1, 1) / depth_mm,
                                       kr(1, 2), 0, 0, 1);
  const cv::Matx33d m = k.inv() * reference_to_frame * plane_to_reference;
  const cv::Vec3d m1(m(0, 0), m(1, 0), m(2, 0)), m2(m(0, 1), m(1, 1), m(2, 1));
  const cv::Vec3d m3(m(0, 2), m(1, 2), m(2, 2));
  const double norms = cv::norm(m1) + cv::norm(m2);
  if (!(norms > 1e-12)) return std::nullopt;
  double lambda = 2.0 / norms;
  if (m3[2] * lambda < 0) lambda = -lambda;  // the plane is in front of the camera
  const cv::Vec3d r1 = lambda * m1, r2 = lambda * m2, t = lambda * m3;
  const cv::Vec3d r3 = r1.cross(r2);
  // The nearest rotation to [r1 r2 r3].
  cv::Matx33d r(r1[0], r2[0], r3[0], r1[1], r2[1], r3[1], r1[2], r2[2], r3[2]);
  cv::SVD svd(cv::Mat(r), cv::SVD::FULL_UV);
  cv::Mat rotation = svd.u * svd.vt;
  if (cv::determinant(rotation) < 0) return std::nullopt;
  cv::Matx44d out = cv::Matx44d::eye();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out(i, j) = rotation.at<double>(i, j);
    out(i, 3) = t[i];
  }
  return out;
}

cv::Matx44f modelOnPlane(const Model3dOverlay& model, const cv::Matx44d& plane_to_camera,
                         const cv::Matx33d& k, cv::Size reference, cv::Size frame) {
  const cv::Point2d at = referenceToPlaneMm(model.at, k, reference, frame);
  cv::Matx44d place = cv::Matx44d::eye();
  place(0, 3) = at.x, place(1, 3) = at.y;
  // glTF is y-up: its +y along the plane's normal towards the camera (-z), its +z along +y.
  const cv::Matx44d axes(1, 0, 0, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1);
  const double s = 1000.0 * model.scale;  // metres -> mm
  const cv::Matx44d scale(s, 0, 0, 0, 0, s, 0, 0, 0, 0, s, 0, 0, 0, 0, 1);
  return cv::Matx44f(plane_to_camera * place * rotationXyz(model.rotation_deg) * axes * scale);
}

cv::Matx44f modelOnTool(const Model3dOverlay& model, const cv::Point2d& tip_px,
                        const std::optional<cv::Point3d>& tip_mm, const cv::Point2d& shaft_from_px,
                        const cv::Matx33d& k) {
  cv::Vec3d tip;
  if (tip_mm) {
    tip = cv::Vec3d(tip_mm->x, tip_mm->y, tip_mm->z);
  } else {
    const cv::Vec3d ray = k.inv() * cv::Vec3d(tip_px.x, tip_px.y, 1.0);
    tip = ray * (model.depth_mm / ray[2]);
  }
  cv::Point2d d = shaft_from_px - tip_px;
  const double n = std::hypot(d.x, d.y);
  d = n > 1e-9 ? d / n : cv::Point2d(0.7071, -0.7071);  // degenerate: from the top right
  const double e = model.elevation_deg * CV_PI / 180;
  const cv::Vec3d z = cv::normalize(cv::Vec3d(d.x * std::cos(e), d.y * std::cos(e), -std::sin(e)));
  const cv::Vec3d towards_camera(0, 0, -1);
  cv::Vec3d y = towards_camera - z * z.dot(towards_camera);
  if (cv::norm(y) < 1e-9) y = cv::Vec3d(0, -1, 0);  // the shaft points at the camera
  y = cv::normalize(y);
  const cv::Vec3d x = y.cross(z);
  cv::Matx44d place = cv::Matx44d::eye();
  for (int i = 0; i < 3; ++i) {
    place(i, 0) = x[i], place(i, 1) = y[i], place(i, 2) = z[i];
    place(i, 3) = tip[i];
  }
  const double s = 1000.0 * model.scale;  // metres -> mm
  const cv::Matx44d scale(s, 0, 0, 0, 0, s, 0, 0, 0, 0, s, 0, 0, 0, 0, 1);
  return cv::Matx44f(place * rotationXyz(model.rotation_deg) * scale);
}

}  // namespace lapar
