#pragma once
// The running sums behind the motion metrics, each constant in cost and memory per sample, so
// the live values and the report's final values come from the same code:
//   MetricAccumulator    one instrument's kinematic metrics over one scope (task or step)
//   VisibilityAccumulator  time seen / not seen (out of view) over one scope
//   PearsonAccumulator   a correlation, by Welford's co-moments
//   SpeedPairer          two hands' speed series brought onto common timestamps
// Does NOT smooth or differentiate (motion_filter.h, motion_derivatives.h) and knows nothing of
// steps or tool names.

#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "tracking/motion/motion_derivatives.h"
#include "tracking/motion/motion_types.h"

namespace lapar {

class MetricAccumulator {
 public:
  MetricAccumulator(double idle_speed, double prominence, bool has_depth,
                    std::optional<cv::Point3d> trocar);

  // Samples in time order; a new segment id means a gap: its chord counts as path length, and
  // no derivative integral spans it.
  void add(const MotionSample& s);

  // The metric values over a scope of span_s seconds of which out_of_view_s were not seen.
  // Working volume is left unset (the hull is computed at the end, motion_hull.h).
  ToolMetrics metrics(double span_s, double out_of_view_s) const;

  int64_t samples() const { return samples_; }
  int64_t derivativeSamples() const { return derivative_samples_; }
  double pathLength() const { return path_; }
  const MotionSample& last() const { return last_; }

 private:
  double idle_speed_, prominence_;
  bool has_depth_;
  std::optional<cv::Point3d> trocar_;

  int64_t samples_ = 0, derivative_samples_ = 0;
  MotionSample first_, last_;
  double path_ = 0, depth_ = 0;
  double motion_s_ = 0, idle_s_ = 0;
  double speed_int_ = 0, acceleration_int_ = 0, jerk_int_ = 0, jerk2_int_ = 0;
  double peak_speed_ = 0;
  cv::Point3d min_, max_;

  // Movements: speed peaks above the idle speed with the given prominence (hysteresis).
  int64_t movements_ = 0;
  bool rising_ = true, peak_started_ = false;
  double run_max_ = 0, run_min_ = 0;

  void addInterval(const MotionSample& a, const MotionSample& b);
  void countMovement(double speed, bool new_segment);
  bool pendingMovement() const { return peak_started_ && rising_ && run_max_ > idle_speed_; }
};

// Time attribution of one tool's rows (visible or not) over a scope [start, end]: an interval
// between two rows counts as seen when the first row is visible and the interval is not a gap.
// Everything else in the scope (before the first row, gaps, not-visible rows) is out of view.
class VisibilityAccumulator {
 public:
  VisibilityAccumulator(double start_s, double end_s, double gap_s)
      : start_(start_s), end_(end_s), gap_(gap_s) {}
  void add(double t_s, bool visible);
  double seenS() const { return seen_s_; }
  // Out of view within [start, until_s].
  double outOfViewS(double until_s) const;
  // How long the tip has not been seen as of its last row (0 when that row is visible).
  double unseenForS() const { return has_prev_ && !prev_visible_ ? prev_t_ - last_seen_t_ : 0; }

 private:
  double start_, end_, gap_;
  bool has_prev_ = false, prev_visible_ = false;
  double prev_t_ = 0, last_seen_t_ = 0, seen_s_ = 0;
};

class PearsonAccumulator {
 public:
  void add(double a, double b);
  int64_t count() const { return n_; }
  // Undefined (nullopt) below 3 pairs or when either series is constant.
  std::optional<double> correlation() const;

 private:
  int64_t n_ = 0;
  double mean_a_ = 0, mean_b_ = 0, m2a_ = 0, m2b_ = 0, cab_ = 0;
};

// Pairs each left-hand speed sample with the right hand's speed at the same time, linearly
// interpolated between the right samples around it (same segment only: never across a gap).
// Both streams arrive in their own time order, either one ahead of the other; pending samples
// are bounded (kMaxPending each), so an absent hand costs no more memory over time.
class SpeedPairer {
 public:
  struct Pair {
    double t_s, left, right;
  };
  void addLeft(const MotionSample& s, std::vector<Pair>& out);
  void addRight(const MotionSample& s, std::vector<Pair>& out);
  static constexpr size_t kMaxPending = 4096;

 private:
  struct Entry {
    double t_s, speed;
    int segment;
  };
  std::deque<Entry> left_, right_;
  double last_left_t_ = -1e300;
  void drain(std::vector<Pair>& out);
};

}  // namespace lapar
