#include "tracking/motion/motion_accumulators.h"

#include <algorithm>
#include <cmath>

namespace lapar {
namespace {

// The share of [0, 1] where a linear ramp from a to b stays below v.
double fractionBelow(double a, double b, double v) {
  if (a < v && b < v) return 1;
  if (a >= v && b >= v) return 0;
  const double crossing = (v - a) / (b - a);
  return a < v ? crossing : 1 - crossing;
}

}  // namespace

MetricAccumulator::MetricAccumulator(double idle_speed, double prominence, bool has_depth,
                                     std::optional<cv::Point3d> trocar)
    : idle_speed_(idle_speed), prominence_(prominence), has_depth_(has_depth), trocar_(trocar) {}

void MetricAccumulator::add(const MotionSample& s) {
  if (samples_ == 0) {
    first_ = s;
    min_ = max_ = s.p;
  } else {
    path_ += norm(s.p - last_.p);
    if (trocar_)
      depth_ += std::abs(norm(s.p - *trocar_) - norm(last_.p - *trocar_));
    else if (has_depth_)
      depth_ += std::abs(s.p.z - last_.p.z);
    if (s.segment == last_.segment) addInterval(last_, s);
  }
  min_ = {std::min(min_.x, s.p.x), std::min(min_.y, s.p.y), std::min(min_.z, s.p.z)};
  max_ = {std::max(max_.x, s.p.x), std::max(max_.y, s.p.y), std::max(max_.z, s.p.z)};
  if (s.has_derivatives) {
    const bool new_segment = derivative_samples_ == 0 || s.segment != last_.segment ||
                             !last_.has_derivatives;
    countMovement(s.speed, new_segment);
    peak_speed_ = std::max(peak_speed_, s.speed);
    ++derivative_samples_;
  }
  last_ = s;
  ++samples_;
}

void MetricAccumulator::addInterval(const MotionSample& a, const MotionSample& b) {
  const double dt = b.t_s - a.t_s;
  if (!a.has_derivatives || !b.has_derivatives || dt <= 0) return;
  motion_s_ += dt;
  speed_int_ += 0.5 * (a.speed + b.speed) * dt;
  acceleration_int_ += 0.5 * (a.acceleration + b.acceleration) * dt;
  jerk_int_ += 0.5 * (a.jerk + b.jerk) * dt;
  jerk2_int_ += 0.5 * (a.jerk * a.jerk + b.jerk * b.jerk) * dt;
  idle_s_ += fractionBelow(a.speed, b.speed, idle_speed_) * dt;
}

void MetricAccumulator::countMovement(double speed, bool new_segment) {
  if (new_segment) {
    if (pendingMovement()) ++movements_;
    peak_started_ = true;
    rising_ = true;
    run_max_ = run_min_ = speed;
    return;
  }
  if (rising_) {
    if (speed > run_max_) {
      run_max_ = speed;
    } else if (speed < run_max_ - prominence_) {
      if (run_max_ > idle_speed_) ++movements_;
      rising_ = false;
      run_min_ = speed;
    }
  } else if (speed < run_min_) {
    run_min_ = speed;
  } else if (speed > run_min_ + prominence_) {
    rising_ = true;
    run_max_ = speed;
  }
}

ToolMetrics MetricAccumulator::metrics(double span_s, double out_of_view_s) const {
  ToolMetrics m;
  m[Metric::kTime] = span_s;
  if (span_s > 0) m[Metric::kOutOfViewPct] = 100.0 * std::clamp(out_of_view_s / span_s, 0.0, 1.0);
  if (samples_ < 2) {
    m.note = "not enough data: " + std::to_string(samples_) + " visible sample(s)";
    return m;
  }
  m[Metric::kPathLength] = path_;
  if (has_depth_ || trocar_) m[Metric::kDepth] = depth_;
  const cv::Point3d extent = max_ - min_;
  if (path_ > 0) {
    m[Metric::kEconomyOfArea] = std::sqrt(extent.x * extent.y) / path_;
    if (has_depth_) m[Metric::kEconomyOfVolume] = std::cbrt(extent.x * extent.y * extent.z) / path_;
    m[Metric::kDistanceEfficiency] = norm(last_.p - first_.p) / path_;
  }
  if (motion_s_ <= 0) {
    m.note = "not enough data for speed, acceleration and jerk: they need " +
             std::to_string(kMinDerivativeSamples) + " visible samples in a row without a gap";
    return m;
  }
  m[Metric::kMeanSpeed] = speed_int_ / motion_s_;
  m[Metric::kMeanAcceleration] = acceleration_int_ / motion_s_;
  m[Metric::kMeanJerk] = jerk_int_ / motion_s_;
  m[Metric::kMotionSmoothness] = std::sqrt(0.5 * jerk2_int_);
  if (path_ > 0 && span_s > 0)
    m[Metric::kNormalisedJerk] = std::sqrt(std::pow(span_s, 5) / (2 * path_ * path_) * jerk2_int_);
  if (peak_speed_ > 0 && jerk2_int_ > 0 && span_s > 0)
    m[Metric::kLogDimensionlessJerk] =
        -std::log(std::pow(span_s, 3) / (peak_speed_ * peak_speed_) * jerk2_int_);
  if (span_s > 0) m[Metric::kIdleTimePct] = 100.0 * std::min(idle_s_ / span_s, 1.0);
  m[Metric::kNumberOfMovements] = static_cast<double>(movements_ + (pendingMovement() ? 1 : 0));
  return m;
}

void VisibilityAccumulator::add(double t_s, bool visible) {
  if (has_prev_) {
    const double a = std::max(prev_t_, start_), b = std::min(t_s, end_);
    if (b > a && prev_visible_ && t_s - prev_t_ <= gap_) seen_s_ += b - a;
  } else {
    last_seen_t_ = t_s;
  }
  if (visible) last_seen_t_ = t_s;
  prev_t_ = t_s;
  prev_visible_ = visible;
  has_prev_ = true;
}

double VisibilityAccumulator::outOfViewS(double until_s) const {
  const double span = std::max(0.0, std::min(until_s, end_) - start_);
  return std::max(0.0, span - seen_s_);
}

void PearsonAccumulator::add(double a, double b) {
  ++n_;
  const double da = a - mean_a_, db = b - mean_b_;
  mean_a_ += da / n_;
  mean_b_ += db / n_;
  m2a_ += da * (a - mean_a_);
  m2b_ += db * (b - mean_b_);
  cab_ += da * (b - mean_b_);
}

std::optional<double> PearsonAccumulator::correlation() const {
  if (n_ < 3) return std::nullopt;
  // A series that does not vary (beyond rounding) has no correlation with anything.
  const auto constant = [this](double m2, double mean) {
    return m2 / n_ <= 1e-10 * mean * mean + 1e-18;
  };
  if (constant(m2a_, mean_a_) || constant(m2b_, mean_b_)) return std::nullopt;
  return std::clamp(cab_ / std::sqrt(m2a_ * m2b_), -1.0, 1.0);
}

void SpeedPairer::addLeft(const MotionSample& s, std::vector<Pair>& out) {
  if (!s.has_derivatives) return;
  left_.push_back({s.t_s, s.speed, s.segment});
  last_left_t_ = s.t_s;
  if (left_.size() > kMaxPending) left_.pop_front();
  drain(out);
}

void SpeedPairer::addRight(const MotionSample& s, std::vector<Pair>& out) {
  if (!s.has_derivatives) return;
  right_.push_back({s.t_s, s.speed, s.segment});
  if (right_.size() > kMaxPending) right_.pop_front();
  drain(out);
}

void SpeedPairer::drain(std::vector<Pair>& out) {
  constexpr double kSameTimeS = 1e-9;
  while (!left_.empty()) {
    const Entry l = left_.front();
    while (right_.size() >= 2 && right_[1].t_s <= l.t_s) right_.pop_front();
    if (right_.empty()) break;
    const Entry r0 = right_[0];
    if (std::abs(r0.t_s - l.t_s) <= kSameTimeS) {
      out.push_back({l.t_s, l.speed, r0.speed});
    } else if (r0.t_s < l.t_s) {
      if (right_.size() < 2) break;  // the right hand has not got there yet
      const Entry r1 = right_[1];
      if (r0.segment == r1.segment) {
        const double w = (l.t_s - r0.t_s) / (r1.t_s - r0.t_s);
        out.push_back({l.t_s, l.speed, r0.speed + w * (r1.speed - r0.speed)});
      }
    }
    left_.pop_front();
  }
  while (right_.size() >= 2 && right_[1].t_s <= last_left_t_) right_.pop_front();
}

}  // namespace lapar
