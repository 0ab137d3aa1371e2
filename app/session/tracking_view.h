#pragma once
// TrackingView: the frame as a lesson's trackers see it. Video wider than kTrackingMaxWidth is
// tracked at the largest integer fraction of its size that fits (1080p at 960x540, 4K at
// 1280x720): the anchors' and tips' cost falls with the area while their error in frame pixels
// stays sub-pixel for anchors and within the detectors' own spread for tips (measured on the
// bench's 1080p lesson run: tip median 5.0 px at 960 px, 4.9 at 1280, 4.9 at full size), and
// what they find is mapped back to frame pixels.
//
//   TrackingViews views(frame_size);
//   const TrackingView& view = views.of(frame, want_bgr);
//   scene.anchors = views.toFrame(anchors.update(view.frame));

#include <vector>

#include <opencv2/core/mat.hpp>

#include "media/ffmpeg/yuv_resampler.h"
#include "media/frame.h"
#include "tracking/scene_state.h"

namespace lapar {

constexpr int kTrackingMaxWidth = 1280;

struct TrackingView {
  Frame frame;  // grey (Frame::yuv.y only, or Frame::image when the frame has no planes)
  cv::Mat bgr;  // when asked for
};

class TrackingViews {
 public:
  explicit TrackingViews(cv::Size frame, int max_width = kTrackingMaxWidth);
  cv::Size size() const { return size_; }
  bool scaled() const { return size_ != frame_; }

  const TrackingView& of(const Frame& frame, bool want_bgr);
  // The frame's BGR at its own size (the frame's image, or converted from its planes).
  cv::Mat fullBgr(const Frame& frame);
  // Tracking pixels -> frame pixels.
  std::vector<AnchorState> toFrame(std::vector<AnchorState> anchors) const;
  std::vector<ToolState> toFrame(std::vector<ToolState> tools) const;

 private:
  cv::Mat bgrOf(const Frame& frame);
  cv::Size frame_, size_;
  YuvResampler resample_, full_resample_;
  TrackingView view_;
};

}  // namespace lapar
