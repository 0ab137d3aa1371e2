#include "lesson/player/anchored_overlay.h"

#include <algorithm>

namespace lapar {

double fadeStep(double opacity, bool visible, double dt_s, double fade_s) {
  const double step = fade_s > 0 ? dt_s / fade_s : 1.0;
  return std::clamp(visible ? opacity + step : opacity - step, 0.0, 1.0);
}

double anchorOpacityStep(double opacity, bool has_pose, double dt_s, double fade_s) {
  return has_pose ? 1.0 : fadeStep(opacity, false, dt_s, fade_s);
}

std::optional<std::array<cv::Point2f, 4>> mapQuad(const cv::Matx33d& h,
                                                  const std::array<cv::Point2d, 4>& corners) {
  std::array<cv::Point2f, 4> out;
  for (int i = 0; i < 4; ++i) {
    const cv::Vec3d q = h * cv::Vec3d(corners[i].x, corners[i].y, 1.0);
    if (!(q[2] > 1e-9)) return std::nullopt;  // at or behind the horizon
    out[i] = cv::Point2f(static_cast<float>(q[0] / q[2]), static_cast<float>(q[1] / q[2]));
  }
  // Convex with the reference's winding, or it would be drawn folded.
  auto turn = [](const cv::Point2d& a, const cv::Point2d& b, const cv::Point2d& c) {
    return (b - a).cross(c - b);
  };
  const double ref = turn(corners[0], corners[1], corners[2]);
  for (int i = 0; i < 4; ++i)
    if (turn(out[i], out[(i + 1) % 4], out[(i + 2) % 4]) * ref <= 0) return std::nullopt;
  return out;
}

AnchoredOverlay::AnchoredOverlay(const std::array<cv::Point2d, 4>& reference_corners,
                                 double fade_s, float max_opacity)
    : corners_(reference_corners), fade_s_(fade_s), max_opacity_(max_opacity) {}

std::optional<QuadItem> AnchoredOverlay::update(const AnchorState& anchor, int64_t t_us,
                                                const ImageSource& image) {
  const bool good = hasPose(anchor.status);
  if (good) last_good_ = anchor.reference_to_frame;
  if (!last_t_us_ || t_us < *last_t_us_) {
    // First frame, or a seek back: no ramp to continue.
    opacity_ = 0.0;
    last_t_us_ = t_us;
  }
  opacity_ = anchorOpacityStep(opacity_, good, (t_us - *last_t_us_) / 1e6, fade_s_);
  last_t_us_ = t_us;
  if (opacity_ <= 0.0 || !last_good_) return std::nullopt;
  const auto quad_corners = mapQuad(*last_good_, corners_);
  if (!quad_corners) return std::nullopt;
  QuadItem quad;
  quad.image = image;
  quad.corners = *quad_corners;
  quad.opacity = static_cast<float>(opacity_) * max_opacity_;
  return quad;
}

}  // namespace lapar
