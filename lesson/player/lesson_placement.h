#pragma once
// Where a lesson's reference-frame content lands in the current frame: through its anchor's
// reference_to_frame, or (screen-fixed) scaled so the reference frame's edges meet the frame's
// (lesson.h's screenToFrame). Both are a homography here, so callers place points, outlines and
// sizes one way. Does NOT track or fade (the player decides whether a lost anchor's last good
// mapping may still be used while fading out).

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/matx.hpp>
#include <opencv2/core/types.hpp>

#include "lesson/format/lesson.h"
#include "tracking/scene_state.h"

namespace lapar {

struct FrameMapping {
  cv::Matx33d reference_to_frame = cv::Matx33d::eye();

  static FrameMapping screen(cv::Size reference, cv::Size frame);
  // nullopt at or behind the horizon.
  std::optional<cv::Point2f> map(const cv::Point2d& p) const;
  // Every point, or empty when any falls behind the horizon.
  std::vector<cv::Point2f> map(const std::vector<cv::Point2d>& points) const;
  // Frame pixels per reference pixel near `p` (the square root of the local area ratio).
  double scaleAt(const cv::Point2d& p) const;
};

const AnchorState* findAnchorState(const SceneState& scene, const std::string& id);

// The mapping of `anchor` ("" = screen-fixed) when it has a pose this frame.
std::optional<FrameMapping> currentMapping(const std::string& anchor, const SceneState& scene,
                                           cv::Size reference, cv::Size frame);

// A target's outline in frame pixels, or nullopt while its anchor has no pose.
std::optional<std::vector<cv::Point2f>> targetInFrame(const LessonTarget& target,
                                                      const SceneState& scene,
                                                      cv::Size reference, cv::Size frame);

bool insidePolygon(const std::vector<cv::Point2f>& polygon, const cv::Point2d& p);

}  // namespace lapar
