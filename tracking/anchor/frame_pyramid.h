#pragma once
// FramePyramid: one frame's grey image and its Lucas–Kanade pyramid (bordered as
// cv::calcOpticalFlowPyrLK wants), built once per frame and shared by every anchor of a tracker:
// frame-to-frame flow, registration and ORB re-acquisition all read it. The levels' Scharr
// derivatives are computed the first time LK asks for them, from the coarsest level it needs:
// a frame where every anchor is registered from its prediction needs none at full size.
//
// Expected usage:
//   FramePyramid pyramid;
//   pyramid.build(frame, params);            // reuses its buffers from frame to frame
//   cv::calcOpticalFlowPyrLK(previous.levels(), pyramid.levels(), ...);
//
// It does not track anything, and keeps no reference to the frame's pixels after build(). Not
// thread-safe, even through const methods (levels() fills a cache).

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "media/frame.h"

namespace lapar {

struct PyramidParams {
  cv::Size window{21, 21};  // the largest LK window used on it (sets the border)
  int max_level = 4;        // 5 levels, as the thesis
};

// The frame as 8-bit grey: its Y plane when it has one (no copy), else converted from BGR/RGBA.
// The result may share the frame's memory.
cv::Mat greyImage(const Frame& frame);
cv::Mat greyImage(const cv::Mat& image);  // grey, BGR or BGRA/RGBA (as BGRA) images

class FramePyramid {
 public:
  void build(const Frame& frame, const PyramidParams& params);
  void build(const cv::Mat& grey, int64_t pts_us, int64_t index, const PyramidParams& params);

  bool empty() const { return images_.empty(); }
  // Interleaved image / derivative levels `from`.. for cv::calcOpticalFlowPyrLK (its level 0
  // is this pyramid's level `from`).
  std::vector<cv::Mat> levels(int from = 0) const;
  int levelCount() const { return static_cast<int>(images_.size()); }
  // Level l's image (level 0 is the frame; level l pixel x sits at level-0 x * 2^l).
  const cv::Mat& image(int level) const { return images_[level]; }
  const cv::Mat& grey() const { return image(0); }
  cv::Size size() const { return empty() ? cv::Size() : grey().size(); }
  int64_t ptsUs() const { return pts_us_; }
  int64_t index() const { return index_; }
  const PyramidParams& params() const { return params_; }

 private:
  std::vector<cv::Mat> images_;
  mutable std::vector<cv::Mat> derivatives_;  // per level, computed when first asked for
  mutable std::vector<bool> derivative_ready_;
  PyramidParams params_;
  int64_t pts_us_ = 0;
  int64_t index_ = 0;
};

}  // namespace lapar
