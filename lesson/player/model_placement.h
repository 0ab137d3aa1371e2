#pragma once
// Where a lesson's 3D model stands: on its anchor's plane, found from the anchor's homography
// alone. The reference picture is taken as the plane seen face-on at a nominal working distance
// by the same camera (a reference frame of the video usually is close to that), so reference
// pixels become millimetres on the plane and the homography to the current frame decomposes
// into the plane's pose. Uncalibrated cameras get intrinsics from a field of view. No GL.

#include <optional>

#include <opencv2/core/matx.hpp>
#include <opencv2/core/types.hpp>

#include "lesson/format/lesson.h"

namespace lapar {

constexpr double kDefaultFovDeg = 70.0;          // a laparoscope's horizontal field of view
constexpr double kReferenceDepthMm = 100.0;      // the reference picture's working distance

// Pinhole intrinsics (pixels, OpenCV convention) for a horizontal field of view.
cv::Matx33d intrinsicsFromFov(cv::Size image_size, double horizontal_fov_deg = kDefaultFovDeg);

// Plane (x, y in mm as the reference picture shows them, z away from the camera) to camera,
// from the reference-to-frame homography and the frame's intrinsics; nullopt when degenerate.
std::optional<cv::Matx44d> planeToCamera(const cv::Matx33d& reference_to_frame,
                                         const cv::Matx33d& frame_camera, cv::Size reference,
                                         cv::Size frame, double depth_mm = kReferenceDepthMm);

// A reference pixel's place on that plane, in mm.
cv::Point2d referenceToPlaneMm(const cv::Point2d& reference_px, const cv::Matx33d& frame_camera,
                               cv::Size reference, cv::Size frame,
                               double depth_mm = kReferenceDepthMm);

// The model's transform into the camera frame: standing at `at` (glTF +y along the plane's
// normal, towards the camera), turned by rotation_deg about the plane's x, y, z, glTF metres
// scaled to mm times `scale`.
cv::Matx44f modelOnPlane(const Model3dOverlay& model, const cv::Matx44d& plane_to_camera,
                         const cv::Matx33d& frame_camera, cv::Size reference, cv::Size frame);

// A model carried by a tracked tip (a model_3d overlay with a `tool`): its origin at the tip,
// in 3D from the tip's millimetres when calibrated (camera frame) or from its pixel at
// `model.depth_mm`; its +z (an instrument model's shaft, towards the handle) along the shaft,
// which leaves the tip towards `shaft_from_px` in the image and rises `model.elevation_deg`
// towards the camera; its +y as near the camera as that allows (an instrument's jaws open in
// the picture's plane); turned by rotation_deg about its own x, y, z first; metres to mm times
// `scale`.
cv::Matx44f modelOnTool(const Model3dOverlay& model, const cv::Point2d& tip_px,
                        const std::optional<cv::Point3d>& tip_mm, const cv::Point2d& shaft_from_px,
                        const cv::Matx33d& frame_camera);

}  // namespace lapar
