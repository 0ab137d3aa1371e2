#pragma once
// Stereo geometry on a calibrated rig (ch. IV): rectification (rows of the two views line up),
// triangulation of matched points into millimetres in the LEFT camera's frame (x right, y down,
// z forward, OpenCV's convention), and monocular depth from a marker of known width as the
// fallback when only one view sees the tip.
//
// Expected usage:
//   StereoRig rig = loadStereoCalibration("calib.yml");
//   Rectification rect = computeRectification(rig, {1280, 1024});
//   rect.remap(left, right, left_rect, right_rect);
//   TipLocator tips(rig, {1280, 1024});
//   std::optional<cv::Point3d> tip_mm = tips.locate(tip_left_px, tip_right_px);
//
// Points are matched between the views only along a rectified row (matchAlongRow), for a tip
// the detector found in the left view alone.

#include <map>
#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tracking/stereo/calibration.h"

namespace lapar {

struct Rectification {
  cv::Size image_size;
  cv::Matx33d R1, R2;  // camera frame -> rectified frame, per view
  cv::Matx34d P1, P2;  // rectified projections (P2 carries -f * baseline)
  cv::Matx44d Q;       // disparity-to-depth
  cv::Rect valid_left, valid_right;
  cv::Mat left_map1, left_map2, right_map1, right_map2;  // for cv::remap (fixed point)
  StereoRig rig;

  double focalPx() const { return P1(0, 0); }
  // Rectified left and right images (BGR or grey), same size as the input.
  void remap(const cv::Mat& left, const cv::Mat& right, cv::Mat& left_out,
             cv::Mat& right_out) const;
  // Raw (distorted) pixel -> rectified pixel, per view.
  std::vector<cv::Point2d> rectifyLeft(const std::vector<cv::Point2d>& raw_px) const;
  std::vector<cv::Point2d> rectifyRight(const std::vector<cv::Point2d>& raw_px) const;
  // Rectified right pixel -> raw (distorted) right pixel.
  cv::Point2d unrectifyRight(cv::Point2d rectified_px) const;
};

// stereoRectify + undistort/rectify maps. alpha 0 keeps only valid pixels, 1 keeps all.
// Throws lapar::Error when image_size is empty or differs from the calibration's.
Rectification computeRectification(const StereoRig& rig, cv::Size image_size, double alpha = 0.0);

// Matched raw (distorted) pixels of the two views -> points in mm in the left camera frame.
// Throws lapar::Error when the lists differ in length.
std::vector<cv::Point3d> triangulate(const StereoRig& rig, const std::vector<cv::Point2d>& left_px,
                                     const std::vector<cv::Point2d>& right_px);
// The same for pixels already in rectified images.
std::vector<cv::Point3d> triangulateRectified(const Rectification& rect,
                                              const std::vector<cv::Point2d>& left_px,
                                              const std::vector<cv::Point2d>& right_px);

// Where the left view's raw pixel left_px appears in the right view: normalised
// cross-correlation of a patch around it along the same rectified row, sub-pixel. Raw right
// pixel, or nullopt when the patch is flat or off the image, or the best score is weak.
struct RowMatchSettings {
  int patch_px = 21;                // odd
  double min_disparity_px = 0;      // the search range along the row
  double max_disparity_px = 256;
  double min_score = 0.8;           // TM_CCOEFF_NORMED
};
std::optional<cv::Point2d> matchAlongRow(const Rectification& rect, const cv::Mat& left_raw,
                                         const cv::Mat& right_raw, cv::Point2d left_px,
                                         const RowMatchSettings& settings = {});

// Pinhole depth of a marker seen width_px wide: Z = f * W / w (mm). nullopt for w <= 0.
std::optional<double> depthFromWidthMm(double focal_px, double width_mm, double width_px);
// Raw pixel + depth -> point in mm in the camera's frame (undistorts first).
cv::Point3d backProject(const CameraIntrinsics& camera, cv::Point2d raw_px, double depth_mm);

// A tip's image position in the left view, and the right view's pixel when matched, in raw
// (distorted) pixel coordinates.
struct TipObservation {
  cv::Point2d left_px;
  std::optional<cv::Point2d> right_px;
  std::optional<double> marker_width_px;  // apparent marker width (monocular fallback)
  std::string tool;                       // whose tip (a per-instrument marker width)
};

// Fills ToolState::tip_mm: triangulates when the right view matched (and the match lies
// within max_row_error_px of the left tip's rectified row), else monocular depth from the
// marker's width, else nothing.
class TipLocator {
 public:
  struct Settings {
    double marker_width_mm = 0;       // 0: no monocular fallback
    // Per instrument (a marker file's width_mm, `lapar calibrate marker --width-mm`); tools
    // not named use marker_width_mm.
    std::map<std::string, double> marker_width_mm_by_tool;
    double max_row_error_px = 4.0;    // epipolar gate on rectified rows
    double min_depth_mm = 1.0;        // points behind or on the lens are rejected
    double max_depth_mm = 5000.0;
  };
  TipLocator(const StereoRig& rig, cv::Size image_size, Settings settings);
  TipLocator(const CameraIntrinsics& camera, Settings settings);  // mono: marker width only
  // Stereo when the file holds a rig, else mono (image_size fills a missing one).
  static TipLocator load(const std::filesystem::path& calibration, cv::Size image_size,
                         Settings settings);

  bool stereo() const { return rect_.has_value(); }
  // The rectification of a stereo locator; nullptr for a mono one.
  const Rectification* rectification() const { return rect_ ? &*rect_ : nullptr; }
  const CameraIntrinsics& leftCamera() const { return left_; }
  // The tip's right-view pixel found along its rectified row (stereo only; else nullopt).
  std::optional<cv::Point2d> matchRight(const cv::Mat& left_raw, const cv::Mat& right_raw,
                                        cv::Point2d left_px,
                                        const RowMatchSettings& settings = {}) const;
  std::optional<cv::Point3d> locate(const TipObservation& tip) const;
  std::optional<cv::Point3d> locate(cv::Point2d left_px,
                                    std::optional<cv::Point2d> right_px = std::nullopt) const {
    return locate(TipObservation{left_px, right_px, std::nullopt});
  }

 private:
  bool plausible(const cv::Point3d& p) const;
  CameraIntrinsics left_;
  std::optional<Rectification> rect_;
  Settings settings_;
};

}  // namespace lapar
