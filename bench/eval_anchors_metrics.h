#pragma once
// Scores of one tracking method on one group of sequences (bench/eval_anchors): success within
// 24 px (the thesis's criterion), error percentiles, STIR's delta_avg, frames reported as
// tracking while wrong, frames to re-acquire after the region returns, drift, time per frame.
//
// Conventions. A frame is "trackable" for an anchor when >= 98 % of its region is inside the
// frame and instruments cover <= 50 % of it; success rate, delta_avg and the error percentiles
// are over trackable frames (a frame without a reported position counts as a failure and has no
// error). "Wrong while tracking" counts every frame, trackable or not, where the method reported
// tracking / reacquired and was off by more than 24 px. A "return" is the first frame that is
// trackable and clear (<= 5 % covered) after at least 5 frames that were not trackable.
//
// The tissue-* groups count as the project's independent evaluation does (Counting::kEveryFrame):
// every frame whose anchor point is inside the picture, whatever covers the anchor or how much
// of its region has left the frame.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "bench/eval_anchors_scenes.h"
#include "tracking/scene_state.h"

namespace lapar {

constexpr double kSuccessPx = 24.0;
constexpr double kDeltaThresholdsPx[] = {4, 8, 16, 32, 64};

struct MethodScore {
  int64_t frames = 0;          // anchor-frames seen
  int64_t trackable = 0;
  int64_t success = 0;
  int64_t within[5] = {};
  int64_t reported = 0;        // trackable anchor-frames with a position
  int64_t wrong_tracking = 0;  // any anchor-frame: reported and off by > 24 px
  int64_t not_tracking = 0;    // any anchor-frame: acquiring or lost
  std::vector<double> errors;  // trackable anchor-frames with a position
  std::vector<int> reacquire_frames;
  int reacquire_never = 0;
  std::vector<double> final_errors;  // per anchor at the end of the sequence (drift)
  int final_lost = 0;
  double seconds = 0.0;        // time in update()
  int64_t updates = 0;         // update() calls (frames)
  int64_t anchor_updates = 0;

  void merge(const MethodScore& other);
  double successRate() const { return trackable ? double(success) / trackable : 0.0; }
  double deltaAvg() const;
  double wrongRate() const { return frames ? double(wrong_tracking) / frames : 0.0; }
  double percentile(double q) const;  // of errors; NaN when none
};

enum class Counting {
  kTrackable,   // >= 98 % of the region in view, <= 50 % covered
  kEveryFrame,  // the anchor's point in view
};

// Follows one anchor through a sequence for one method.
class AnchorScorer {
 public:
  explicit AnchorScorer(Counting counting = Counting::kTrackable) : counting_(counting) {}
  void add(const AnchorTruth& truth, const AnchorState& state, const cv::Point2d& point,
           MethodScore& score);
  // At the end of the sequence: open returns count as never; the last frames give the drift.
  void finish(MethodScore& score, bool record_drift);

 private:
  bool counts(const AnchorTruth& truth) const;

  Counting counting_;
  int absent_streak_ = 0;
  std::optional<int> waiting_since_;  // frames since the region returned, while not yet found
  std::vector<std::optional<double>> tail_;  // error of the last frames (nullopt: not reported)
};

}  // namespace lapar
