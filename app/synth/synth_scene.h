#pragma once
// SynthScene: the synthetic box-trainer scene behind `lapar synth`: a training plate with a
// feature-rich procedural texture and a printed cutting pattern, an endoscope pivoting about its
// trocar, and up to two instruments working over the plate. Everything is a deterministic
// function of (options, time), so every frame has exact ground truth: the homography from the
// plate's reference image to the frame and each instrument tip's pixel position.
//
// This file is the scene model only (geometry, trajectories, truth, DrawList); the renderer
// draws the DrawList and applies the endoscope look (app/synth/endoscope_look.h).
//
// World frame (millimetres): X right and Y down along the plate's reference image, Z = X x Y
// points into the plate, the plate lies in Z = 0 centred on the origin, the camera is at Z < 0.
// Camera frame: OpenCV's (x right, y down, z forward).

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>

#include "lesson/draw/draw_list.h"
#include "media/frame.h"

namespace lapar {

enum class CameraMotion { kPan, kTilt, kDiagonal, kZoom, kRoll, kShake, kMixed };

// "pan" | "tilt" | "diagonal" | "zoom" | "roll" | "shake" | "mixed" (UsageError otherwise).
CameraMotion parseCameraMotion(const std::string& name);

struct SynthOptions {
  int width = 1280;
  int height = 720;
  double seconds = 10.0;
  Rational frame_rate{30, 1};
  uint64_t seed = 1;
  CameraMotion motion = CameraMotion::kMixed;
  int tools = 2;                 // 0, 1 (left) or 2 (left and right)
  double hfov_deg = 70.0;        // horizontal field of view of the pinhole camera
  double distortion_k1 = 0.0;    // radial distortion (OpenCV k1 on normalised coordinates)
  double noise_sigma = 2.0;      // sensor noise, 8-bit levels
  double vignetting = 0.45;      // darkening at the image corners, 0..1
  double specular = 1.0;         // strength of wet-surface glints, 0 = none
  bool motion_blur = true;       // average sub-frames over the shutter on fast moves
  double shutter_s = 1.0 / 60;   // exposure time for motion blur
};

struct PlateSpec {
  double width_mm = 240.0;
  double height_mm = 180.0;
  int width_px = 2400;   // reference image size: 0.1 mm per pixel
  int height_px = 1800;
  double mmPerPx() const { return width_mm / width_px; }
};

struct CameraPose {
  cv::Matx33d rotation = cv::Matx33d::eye();  // world -> camera
  cv::Vec3d translation;                      // X_camera = rotation * X_world + translation
  cv::Vec3d center() const { return -(rotation.t() * translation); }
};

struct ToolPose {
  std::string id;          // "left" or "right"
  cv::Vec3d tip_mm;        // closed-jaw tip, world
  cv::Vec3d trocar_mm;     // where the shaft enters the box
  double jaw_open = 0.0;   // 0 closed .. 1 wide open
};

struct SceneSample {
  double t_s = 0.0;
  CameraPose camera;
  std::vector<ToolPose> tools;
};

struct ToolTruth {
  std::string id;
  cv::Point2d tip_px;     // in the output (distorted) image
  bool visible = false;   // in front of the camera and inside the image
};

struct FrameTruth {
  int64_t frame = 0;
  double t_s = 0.0;
  cv::Matx33d plate_to_frame;   // plate reference pixels -> undistorted frame pixels
  std::vector<ToolTruth> tools;
};

class SynthScene {
 public:
  explicit SynthScene(const SynthOptions& options, const PlateSpec& plate = {});

  const SynthOptions& options() const { return options_; }
  const PlateSpec& plate() const { return plate_; }
  int64_t frameCount() const;
  double frameTime(int64_t frame) const;

  SceneSample sample(double t_s) const;
  cv::Matx33d cameraMatrix() const { return camera_matrix_; }
  cv::Matx33d plateToFrame(const CameraPose& camera) const;
  FrameTruth truth(int64_t frame) const;

  // The undistorted scene at one instant: the plate, then instruments (far to near).
  DrawList drawList(const SceneSample& sample) const;
  DrawList plateDrawList(const SceneSample& sample) const;
  DrawList toolDrawList(const SceneSample& sample) const;
  // Plate millimetres (X, Y) -> undistorted frame pixels.
  cv::Matx33d plateMmToFrame(const CameraPose& camera) const;
  // Plate texture coordinates (0..1 across the plate's outer edges) -> undistorted frame pixels.
  cv::Matx33d plateUvToFrame(const CameraPose& camera) const;

  // Sub-frame times for motion blur around frame `frame` (one time when blur is off or the
  // image barely moves during the shutter).
  std::vector<double> exposureTimes(int64_t frame) const;

  // Projects a world point into the undistorted image; nullopt when behind the camera.
  std::optional<cv::Point2d> project(const CameraPose& camera, const cv::Vec3d& world_mm) const;
  // Applies the radial distortion to an undistorted image point.
  cv::Point2d distort(const cv::Point2d& undistorted_px) const;
  // The DrawList is drawn for a slightly wider virtual camera when barrel distortion needs
  // scene beyond the frame's edges: render pixel = centre + (undistorted pixel - centre) / scale.
  double renderScale() const { return render_scale_; }

  const ImageSource& plateImage() const { return plate_image_; }

 private:
  struct Trajectory;
  CameraPose cameraAt(double t_s) const;
  ToolPose toolAt(int tool, double t_s) const;
  void addPlate(const CameraPose& camera, DrawList& list) const;
  void addTool(const CameraPose& camera, const ToolPose& tool, DrawList& list) const;

  SynthOptions options_;
  PlateSpec plate_;
  cv::Point2f toRender(const cv::Point2d& undistorted_px) const;
  cv::Matx33d camera_matrix_;
  double render_scale_ = 1.0;
  ImageSource plate_image_;
  ImageSource shaft_image_;
  ImageSource jaw_image_;
  std::vector<double> motion_params_;  // random phases and frequencies, drawn from the seed
};

// The plate's reference image (RGBA): procedural texture plus the printed pattern.
cv::Mat makePlateTexture(const PlateSpec& plate, uint64_t seed);
// Where the wet plate glints (CV_8UC1 over the plate, soft spots about 0.3-1 mm across).
cv::Mat makeGlintMask(const PlateSpec& plate, uint64_t seed);

// Writes truth rows as CSV: frame,t_s,h00..h22,<tool>_x_px,<tool>_y_px,<tool>_visible,...
std::string truthCsvHeader(const std::vector<std::string>& tool_ids);
std::string truthCsvRow(const FrameTruth& truth);

}  // namespace lapar
