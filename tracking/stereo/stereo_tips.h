#pragma once
// StereoTips: millimetres for the tracked tips (ch. IV), from a calibrated stereo pair or, with
// one camera, from the apparent width of something of known width (a marker band, the shaft).
//
// Inputs per frame: the ToolTracker's states for the LEFT view (and its assigned candidates),
// the raw left and right images. Output: ToolState::tip_mm filled (left camera frame, mm) for
// every tip that is not out of view and could be located; left empty otherwise.
//
// How the right view is matched, per tip:
//   1. the same detector runs on the right view; a right candidate whose rectified row lies
//      within max_row_error_px of the left candidate's, with a positive disparity in range and
//      a similar shaft direction, is its match (one right candidate per tip). The disparity of
//      the two raw detections is then applied to the exported (filtered) left tip, so the 3D
//      point projects exactly onto x_px,y_px;
//   2. otherwise NCC along the rectified row at the tip (matchAlongRow);
//   3. otherwise, with a marker width, monocular depth from the candidate's width_px, filtered
//      over the instrument's consecutive detections: the width's jitter from frame to frame
//      (a few per cent, the edges on the pixel grid) is as many per cent of depth, and a
//      path length in mm would add it up.
//
// Expected usage:
//   StereoTips mm(TipLocator::load("calib.yml", {1280, 1024}, {}), createToolDetector("shaft"));
//   states = tracker.update(left);
//   mm.locate(states, tracker, left.image, right.image);
//
// It does NOT track (ToolTracker does) or rectify whole frames.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "tracking/scene_state.h"
#include "tracking/stereo/stereo.h"
#include "tracking/tools/tool_detector.h"
#include "tracking/tools/tool_tracker.h"

namespace lapar {

struct StereoTipsSettings {
  double min_score = 0.15;          // right-view candidates below it are ignored
  double max_row_error_px = 4.0;    // rectified rows of left and right detections
  double min_disparity_px = 0.5;
  double max_disparity_frac = 0.5;  // of the image width
  double max_angle_deg = 25;        // between the two views' shaft directions
  // Gain of the alpha-beta filter on each instrument's apparent width (1: none; its rate
  // gain is a^2 / (2 - a)). 0.15 cuts the depth's frame-to-frame jitter 7-fold on a shaft
  // moving in depth (docs/BENCHMARKS.md, 3D tips).
  double width_smoothing = 0.15;
};

struct StereoTipsStats {
  int64_t located_stereo = 0;  // from the right view's detection
  int64_t located_ncc = 0;     // from the row match
  int64_t located_mono = 0;    // from the width
  int64_t unlocated = 0;       // in view, no millimetres
};

class StereoTips {
 public:
  // right_detector: runs on the right view (stereo locators only; may be null: NCC only).
  StereoTips(TipLocator locator, std::unique_ptr<ToolDetector> right_detector,
             StereoTipsSettings settings = {});

  // right: the raw right view (ignored, and may be empty, for a mono locator).
  void locate(std::vector<ToolState>& states, const ToolTracker& tracker, const cv::Mat& left,
              const cv::Mat& right);

  const TipLocator& locator() const { return locator_; }
  const StereoTipsStats& stats() const { return stats_; }

 private:
  // The instrument's apparent width, smoothed while it is detected in consecutive frames.
  double smoothedWidth(const std::string& tool, double width_px);
  struct Width {
    double log_px = 0;
    double rate = 0;     // per frame
    int64_t frame = -2;  // locate()'s count when last updated
  };
  std::map<std::string, Width> widths_;
  int64_t frames_ = 0;
  TipLocator locator_;
  std::unique_ptr<ToolDetector> right_detector_;
  StereoTipsSettings settings_;
  StereoTipsStats stats_;
};

}  // namespace lapar
