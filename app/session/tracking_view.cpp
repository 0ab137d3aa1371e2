#include "app/session/tracking_view.h"

#include <opencv2/imgproc.hpp>

#include "media/error.h"

namespace lapar {
namespace {

cv::Size trackingSize(cv::Size frame, int max_width) {
  if (frame.width <= max_width) return frame;
  const int k = (frame.width + max_width - 1) / max_width;  // the smallest divisor that fits
  // Even sizes, as I420 frames have.
  const auto even = [k](int v) { return std::max(2, static_cast<int>(std::lround(v / (2.0 * k))) * 2); };
  return {even(frame.width), even(frame.height)};
}

}  // namespace

TrackingViews::TrackingViews(cv::Size frame, int max_width)
    : frame_(frame), size_(trackingSize(frame, max_width)) {}

const TrackingView& TrackingViews::of(const Frame& frame, bool want_bgr) {
  view_.frame = Frame{};
  view_.frame.pts_us = frame.pts_us;
  view_.frame.index = frame.index;
  view_.bgr.release();
  if (!scaled()) {
    view_.frame.yuv = frame.yuv;
    view_.frame.image = frame.image;
    if (want_bgr) view_.bgr = bgrOf(frame);
    return view_;
  }
  if (!frame.yuv.empty()) {
    resample_.resample(frame.yuv, size_);
    view_.frame.yuv = resample_.planes();
  } else {
    cv::resize(frame.image, view_.frame.image, size_, 0, 0, cv::INTER_AREA);
  }
  if (want_bgr) view_.bgr = bgrOf(frame);
  return view_;
}

cv::Mat TrackingViews::bgrOf(const Frame& frame) {
  if (!frame.image.empty() && frame.image.channels() == 3) {
    if (!scaled()) return frame.image;
    cv::Mat small;
    cv::resize(frame.image, small, size_, 0, 0, cv::INTER_AREA);
    return small;
  }
  if (frame.yuv.empty())
    throw Error("tracking: frame " + std::to_string(frame.index) + " has no BGR image or YUV planes");
  if (!scaled()) return fullBgr(frame);
  return resample_.bgr();  // of the planes of(frame) just scaled
}

cv::Mat TrackingViews::fullBgr(const Frame& frame) {
  if (!frame.image.empty() && frame.image.channels() == 3) return frame.image;
  if (frame.yuv.empty())
    throw Error("tracking: frame " + std::to_string(frame.index) + " has no BGR image or YUV planes");
  full_resample_.resample(frame.yuv, {frame.yuv.y.cols, frame.yuv.y.rows});
  return full_resample_.bgr();
}

std::vector<AnchorState> TrackingViews::toFrame(std::vector<AnchorState> anchors) const {
  if (!scaled()) return anchors;
  const double sx = static_cast<double>(frame_.width) / size_.width;
  const double sy = static_cast<double>(frame_.height) / size_.height;
  // Pixel centres: frame x = (tracking x + 0.5) * sx - 0.5 (how resizing samples).
  const cv::Matx33d up(sx, 0, 0.5 * (sx - 1), 0, sy, 0.5 * (sy - 1), 0, 0, 1);
  for (AnchorState& a : anchors) a.reference_to_frame = up * a.reference_to_frame;
  return anchors;
}

std::vector<ToolState> TrackingViews::toFrame(std::vector<ToolState> tools) const {
  if (!scaled()) return tools;
  const double sx = static_cast<double>(frame_.width) / size_.width;
  const double sy = static_cast<double>(frame_.height) / size_.height;
  for (ToolState& t : tools) {
    t.tip_px = {(t.tip_px.x + 0.5) * sx - 0.5, (t.tip_px.y + 0.5) * sy - 0.5};
    t.velocity_px_s = {t.velocity_px_s.x * sx, t.velocity_px_s.y * sy};
  }
  return tools;
}

}  // namespace lapar
