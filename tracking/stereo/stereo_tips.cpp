#include "tracking/stereo/stereo_tips.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace lapar {
namespace {

double angleDeg(const cv::Vec2d& a, const cv::Vec2d& b) {
  const double na = cv::norm(a), nb = cv::norm(b);
  if (na < 1e-9 || nb < 1e-9) return 0;  // unknown direction: no constraint
  return std::acos(std::clamp(a.dot(b) / (na * nb), -1.0, 1.0)) * 180.0 / CV_PI;
}

}  // namespace

StereoTips::StereoTips(TipLocator locator, std::unique_ptr<ToolDetector> right_detector,
                       StereoTipsSettings settings)
    : locator_(std::move(locator)),
      right_detector_(std::move(right_detector)),
      settings_(settings) {}

double StereoTips::smoothedWidth(const std::string& tool, double width_px) {
  // An alpha-beta filter on the log (depth is f * W / w, so a ratio): it follows a steady
  // move towards or away from the camera without lagging behind it.
  Width& w = widths_[tool];
  const double now = std::log(width_px);
  if (w.frame == frames_ - 1) {
    const double a = settings_.width_smoothing, b = a * a / (2 - a);
    w.log_px += w.rate;
    const double residual = now - w.log_px;
    w.log_px += a * residual;
    w.rate += b * residual;
  } else {
    w = {now, 0, 0};
  }
  w.frame = frames_;
  return std::exp(w.log_px);
}

void StereoTips::locate(std::vector<ToolState>& states, const ToolTracker& tracker,
                        const cv::Mat& left, const cv::Mat& right) {
  ++frames_;
  const Rectification* rect = locator_.rectification();
  // The right view's candidates, rectified once.
  std::vector<ToolCandidate> right_candidates;
  std::vector<cv::Point2d> right_rect;
  std::vector<bool> taken;
  if (rect && right_detector_ && !right.empty()) {
    for (ToolCandidate& c : right_detector_->detect(right))
      if (c.score >= settings_.min_score) right_candidates.push_back(std::move(c));
    std::vector<cv::Point2d> raw;
    for (const ToolCandidate& c : right_candidates) raw.push_back(c.tip_px);
    right_rect = rect->rectifyRight(raw);
    taken.assign(right_candidates.size(), false);
  }
  const double max_disparity = settings_.max_disparity_frac * left.cols;

  for (ToolState& s : states) {
    s.tip_mm.reset();
    if (s.visibility == ToolVisibility::kOutOfView) continue;
    const std::optional<ToolCandidate> seen = tracker.assignedCandidate(s.id);
    if (rect) {
      const cv::Point2d tip_rect = rect->rectifyLeft({s.tip_px}).front();
      // 1. The right view's own detection of this instrument.
      if (seen && !right_candidates.empty()) {
        const cv::Point2d l = rect->rectifyLeft({seen->tip_px}).front();
        int best = -1;
        double best_cost = std::numeric_limits<double>::infinity();
        for (size_t i = 0; i < right_candidates.size(); ++i) {
          const double row = std::abs(l.y - right_rect[i].y), d = l.x - right_rect[i].x;
          if (taken[i] || row > settings_.max_row_error_px || d < settings_.min_disparity_px ||
              d > max_disparity ||
              angleDeg(seen->shaft_dir, right_candidates[i].shaft_dir) > settings_.max_angle_deg)
            continue;
          if (row < best_cost) best_cost = row, best = static_cast<int>(i);
        }
        if (best >= 0) {
          const double disparity = l.x - right_rect[best].x;
          const cv::Point2d r = rect->unrectifyRight({tip_rect.x - disparity, tip_rect.y});
          if ((s.tip_mm = locator_.locate(s.tip_px, r))) {
            taken[best] = true;
            ++stats_.located_stereo;
            continue;
          }
        }
      }
      // 2. Correlation along the row, at the exported tip.
      if (!right.empty()) {
        RowMatchSettings row;
        row.min_disparity_px = settings_.min_disparity_px;
        row.max_disparity_px = max_disparity;
        if (const auto r = locator_.matchRight(left, right, s.tip_px, row)) {
          if ((s.tip_mm = locator_.locate(s.tip_px, *r))) {
            ++stats_.located_ncc;
            continue;
          }
        }
      }
    }
    // 3. Monocular: the apparent width of the detection (marker band or shaft).
    if (seen && seen->width_px > 0) {
      const double width_px = smoothedWidth(s.id, seen->width_px);
      s.tip_mm = locator_.locate(TipObservation{s.tip_px, std::nullopt, width_px, s.id});
      if (s.tip_mm) {
        ++stats_.located_mono;
        continue;
      }
    }
    ++stats_.unlocated;
  }
}

}  // namespace lapar
