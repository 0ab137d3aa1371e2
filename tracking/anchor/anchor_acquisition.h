#pragma once
// Finding an anchor anywhere in a frame: ORB keypoints of the whole frame (computed at most once
// per frame, shared by every anchor that needs them), matched against an anchor's reference
// descriptors with a ratio test and a robust fit. The result is only a candidate: the tracker
// verifies it by registration before it believes it.

#include <optional>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>

#include "tracking/anchor/anchor_template.h"
#include "tracking/anchor/frame_pyramid.h"

namespace lapar {

struct FrameKeypoints {
  std::vector<cv::Point2f> positions;  // frame pixels (level 0)
  cv::Mat descriptors;                 // one ORB descriptor per row
};

// ORB on the first pyramid level no wider than max_side_px (a 1080p frame is searched at
// 960x540).
FrameKeypoints detectFrameKeypoints(const FramePyramid& frame, int features, int max_side_px);

struct AcquireParams {
  double ratio = 0.8;            // Lowe's ratio test
  int min_inliers = 12;          // consistent matches needed for a candidate
  double threshold_px = 4.0;     // fit threshold at the detection level
};

// A candidate reference -> frame model, or nullopt.
std::optional<cv::Matx33d> matchAnchor(const AnchorTemplate& anchor, const FrameKeypoints& frame,
                                       const AcquireParams& params = {});

}  // namespace lapar
