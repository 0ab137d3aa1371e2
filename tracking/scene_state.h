#pragma once
// SceneState: what tracking knows about one frame, stamped with that frame's pts_us.
// Produced by the trackers, consumed by the LessonPlayer and the motion analyser.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

namespace lapar {

enum class AnchorStatus { kAcquiring, kTracking, kLost, kReacquired };

struct AnchorState {
  std::string id;
  AnchorStatus status = AnchorStatus::kAcquiring;
  // Valid when tracking / reacquired; when lost it still holds the last good model.
  cv::Matx33d reference_to_frame = cv::Matx33d::eye();
  double confidence = 0.0;        // 0..1; 0 unless tracking / reacquired
  int inliers = 0;                // features that agreed with the model this frame
  double time_since_good_s = 0;   // since the last tracking / reacquired frame (0 on one)
};

// True for the statuses whose reference_to_frame may be drawn with.
inline bool hasPose(AnchorStatus status) {
  return status == AnchorStatus::kTracking || status == AnchorStatus::kReacquired;
}

enum class ToolVisibility { kVisible, kOccluded, kOutOfView };

struct ToolState {
  std::string id;                       // e.g. "left", "right"
  ToolVisibility visibility = ToolVisibility::kOutOfView;
  cv::Point2d tip_px;
  std::optional<cv::Point3d> tip_mm;    // when calibrated
  cv::Point2d velocity_px_s;
  double confidence = 0.0;
};

struct CameraIntrinsics {
  cv::Matx33d camera_matrix = cv::Matx33d::eye();
  std::vector<double> distortion;  // OpenCV order k1, k2, p1, p2[, k3...]
  int width = 0;
  int height = 0;
};

struct SceneState {
  int64_t pts_us = 0;
  int64_t frame_index = 0;
  std::vector<AnchorState> anchors;
  std::vector<ToolState> tools;
  std::optional<CameraIntrinsics> intrinsics;
};

std::string toString(AnchorStatus status);
std::string toString(ToolVisibility visibility);

}  // namespace lapar
