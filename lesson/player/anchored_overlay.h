#pragma once
// AnchoredOverlay: a picture pinned to an anchor. Its four corners are given in the anchor's
// reference frame and carried into the current frame by the anchor's reference_to_frame, so the
// compositor's projective quad keeps it on the plate as the camera moves. When the anchor stops
// tracking, the picture fades out within `fade_s` where it was last seen (guidance must never
// be drawn where it does not belong), and shows again at once when the anchor is verified
// again: a verified pose is where the picture belongs, and a fade-in would hide guidance the
// trainee needs for 0.2 s after every loss. The fade-out runs on the lesson clock (t_us), so it
// takes the same time at any frame rate; a brief loss dims the picture rather than blinking it.
//
// Expected usage, once per frame:
//   if (auto quad = overlay.update(state_of_its_anchor, frame.pts_us, clip.at(frame.pts_us)))
//     list.items.push_back(*quad);
//
// It draws nothing itself and knows no tracker; a jump back in time (a seek) restarts the ramp.

#include <array>
#include <cstdint>
#include <optional>

#include <opencv2/core/matx.hpp>
#include <opencv2/core/types.hpp>

#include "lesson/draw/draw_list.h"
#include "tracking/scene_state.h"

namespace lapar {

constexpr double kAnchorFadeS = 0.2;

// One step of the opacity ramp: from `opacity` towards 1 (visible) or 0 by dt_s / fade_s.
double fadeStep(double opacity, bool visible, double dt_s, double fade_s);
// An anchor's opacity: 1 at once while its anchor has a pose, else down by dt_s / fade_s.
double anchorOpacityStep(double opacity, bool has_pose, double dt_s, double fade_s);

class AnchoredOverlay {
 public:
  // Corners in QuadItem order (tl, tr, br, bl), reference-frame pixels.
  explicit AnchoredOverlay(const std::array<cv::Point2d, 4>& reference_corners,
                           double fade_s = kAnchorFadeS, float max_opacity = 1.0f);

  // The quad to draw at lesson time t_us, or nullopt while fully transparent or never placed.
  std::optional<QuadItem> update(const AnchorState& anchor, int64_t t_us,
                                 const ImageSource& image);
  double opacity() const { return opacity_; }
  const std::array<cv::Point2d, 4>& referenceCorners() const { return corners_; }

 private:
  std::array<cv::Point2d, 4> corners_;
  double fade_s_;
  float max_opacity_;
  double opacity_ = 0.0;
  std::optional<int64_t> last_t_us_;
  std::optional<cv::Matx33d> last_good_;
};

// Where `corners` land under h, or nullopt when the quad would fold or cross the horizon.
std::optional<std::array<cv::Point2f, 4>> mapQuad(const cv::Matx33d& h,
                                                  const std::array<cv::Point2d, 4>& corners);

}  // namespace lapar
