#include "bench/eval_anchors_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "media/geometry.h"

namespace lapar {
namespace {

constexpr int kAbsentFrames = 5;
constexpr size_t kDriftTail = 15;  // frames averaged for the final (drift) error

bool clear(const AnchorTruth& t) { return t.inside >= 0.98 && t.occluded <= 0.05; }

}  // namespace

bool AnchorScorer::counts(const AnchorTruth& t) const {
  if (counting_ == Counting::kEveryFrame) return t.centre_inside;
  return t.inside >= 0.98 && t.occluded <= 0.5;
}

void MethodScore::merge(const MethodScore& o) {
  frames += o.frames;
  trackable += o.trackable;
  success += o.success;
  for (int i = 0; i < 5; ++i) within[i] += o.within[i];
  reported += o.reported;
  wrong_tracking += o.wrong_tracking;
  not_tracking += o.not_tracking;
  errors.insert(errors.end(), o.errors.begin(), o.errors.end());
  reacquire_frames.insert(reacquire_frames.end(), o.reacquire_frames.begin(),
                          o.reacquire_frames.end());
  reacquire_never += o.reacquire_never;
  final_errors.insert(final_errors.end(), o.final_errors.begin(), o.final_errors.end());
  final_lost += o.final_lost;
  seconds += o.seconds;
  updates += o.updates;
  anchor_updates += o.anchor_updates;
}

double MethodScore::deltaAvg() const {
  if (!trackable) return 0.0;
  double sum = 0;
  for (int i = 0; i < 5; ++i) sum += double(within[i]) / trackable;
  return sum / 5;
}

double MethodScore::percentile(double q) const {
  if (errors.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> e = errors;
  const size_t k = std::min(e.size() - 1, static_cast<size_t>(q * (e.size() - 1) + 0.5));
  std::nth_element(e.begin(), e.begin() + k, e.end());
  return e[k];
}

void AnchorScorer::add(const AnchorTruth& truth, const AnchorState& state,
                       const cv::Point2d& point, MethodScore& score) {
  const bool pose = hasPose(state.status);
  const double error =
      pose ? cv::norm(applyHomography(state.reference_to_frame, point) -
                      applyHomography(truth.h, point))
           : std::numeric_limits<double>::infinity();
  ++score.frames;
  if (pose && error > kSuccessPx) ++score.wrong_tracking;
  if (!pose) ++score.not_tracking;
  if (counts(truth)) {
    ++score.trackable;
    if (pose) {
      ++score.reported;
      score.errors.push_back(error);
    }
    if (error <= kSuccessPx) ++score.success;
    for (int i = 0; i < 5; ++i) score.within[i] += error <= kDeltaThresholdsPx[i];
  }
  // Returns: count the frames from the region's return to the first good position.
  if (!counts(truth)) {
    ++absent_streak_;
  } else {
    if (absent_streak_ >= kAbsentFrames && clear(truth) && !waiting_since_) waiting_since_ = 0;
    if (clear(truth)) absent_streak_ = 0;
  }
  if (waiting_since_) {
    if (error <= kSuccessPx) {
      score.reacquire_frames.push_back(*waiting_since_);
      waiting_since_.reset();
    } else {
      ++*waiting_since_;
    }
  }
  tail_.push_back(pose ? std::optional<double>(error) : std::nullopt);
  if (tail_.size() > kDriftTail) tail_.erase(tail_.begin());
}

void AnchorScorer::finish(MethodScore& score, bool record_drift) {
  if (waiting_since_) ++score.reacquire_never;
  waiting_since_.reset();
  if (!record_drift) return;
  double sum = 0;
  int n = 0;
  for (const auto& e : tail_)
    if (e) sum += *e, ++n;
  if (n * 2 >= static_cast<int>(tail_.size()) && n > 0)
    score.final_errors.push_back(sum / n);
  else
    ++score.final_lost;
}

}  // namespace lapar
