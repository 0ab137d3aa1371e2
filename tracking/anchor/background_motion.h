#pragma once
// BackgroundMotion: the camera's frame-to-frame motion, measured on the whole picture.
//
// Corner features spread over the previous frame (on a coarse pyramid level, away from glare)
// are followed into the current frame with pyramidal LK and a forward-backward check, and a
// homography is fitted robustly: instruments and other independently moving things are its
// outliers while they cover less of the picture than the tissue does. The tracker uses it to
// predict every anchor (a fast or blurred frame starts from where the scene went) and to carry
// an anchor over frames where it cannot be verified itself (covered, blurred, partly out of
// view), under the reporting rules of LkAnchorTracker.
//
// Expected usage, once per frame after both pyramids are built:
//   if (auto m = motion.estimate(previous, current)) h = m->h * h;
//
// Not thread-safe; one per video stream.

#include <optional>
#include <vector>

#include <opencv2/core/matx.hpp>

#include "tracking/anchor/frame_pyramid.h"

namespace lapar {

struct BackgroundMotionParams {
  int max_side_px = 480;       // features are tracked on the first level no wider than this
  int features = 240;          // corners looked for per frame
  double fb_px = 0.5;          // forward-backward disagreement allowed, at that level
  double threshold_px = 1.0;   // homography inlier threshold, at that level
  int min_inliers = 24;        // a motion needs this many agreeing features ...
  double min_inlier_fraction = 0.5;  // ... and this share of those followed
  int glare_level = 235;       // no features on glare (see TemplateParams)
  // The last motion's inlier features are followed on into the next frame; new corners are
  // detected only when fewer than this fraction of `features` is left (a pan takes them out of
  // the picture, an instrument off the tissue). 0: detected afresh every frame.
  double keep_fraction = 0.6;
};

struct BackgroundStep {
  cv::Matx33d h = cv::Matx33d::eye();  // previous frame -> current frame, level-0 pixels
  int inliers = 0;
  double inlier_fraction = 0;
};

class BackgroundMotion {
 public:
  explicit BackgroundMotion(const BackgroundMotionParams& params = {}) : params_(params) {}
  // The motion from `previous` to `current` (same size), or nullopt when the picture does not
  // agree on one (too few features, or no majority).
  std::optional<BackgroundStep> estimate(const FramePyramid& previous, const FramePyramid& current);

 private:  std::vector<cv::Point2f> features(const cv::Mat& image);

  BackgroundMotionParams params_;
  cv::Matx33d last_ = cv::Matx33d::eye();  // the last motion: the next one's first guess
  bool have_last_ = false;
  std::vector<cv::Point2f> kept_;  // the last motion's inliers, in its current frame
};

}  // namespace lapar
