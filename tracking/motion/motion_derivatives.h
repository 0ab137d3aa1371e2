#pragma once
// Velocity, acceleration and jerk of a smoothed tip trajectory by local cubic least squares:
// Savitzky-Golay's cubic, fitted on the samples' actual timestamps (so irregular sampling needs
// no resampling) over +-half the window around each sample, at least 2 samples a side, at most
// 32. Where a segment starts or ends, the fit takes its points from the one side it has.
// Streaming: push the samples of one gap-free segment in time order; each sample comes out
// once the samples its window needs have arrived (half a window later), so live values lag by
// half the window. Memory is a fixed ring.
// Does NOT smooth positions (motion_filter.h does) or decide where segments end.

#include <array>
#include <cmath>
#include <vector>

#include <opencv2/core/types.hpp>

namespace lapar {

// Euclidean length of a 3D vector.
inline double norm(const cv::Point3d& p) { return std::sqrt(p.dot(p)); }

// One smoothed trajectory sample with its derivatives (length unit, seconds).
struct MotionSample {
  double t_s = 0;
  cv::Point3d p;
  cv::Point3d v, a, j;
  double speed = 0, acceleration = 0, jerk = 0;  // norms of v, a, j
  int segment = 0;
  bool has_derivatives = false;  // false in segments too short for a cubic
};

// A least-squares cubic p(t) = sum c_k ((t - t_ref) / scale)^k through n >= 4 points.
struct Cubic3 {
  std::array<cv::Point3d, 4> c;
  double t_ref = 0, scale = 1;
  cv::Point3d at(double t_s) const;
  // The k-th time derivative (k = 1..3) at t_ref.
  cv::Point3d derivativeAtRef(int k) const;
};
Cubic3 fitCubic(const double* t_s, const cv::Point3d* p, int n, double t_ref);

// Linear interpolation of every field (a and b of one segment), for cutting at step edges.
MotionSample interpolate(const MotionSample& a, const MotionSample& b, double t_s);

class DerivativeWindow {
 public:
  explicit DerivativeWindow(double window_s) : half_s_(0.5 * window_s) {}

  // Adds the next sample of segment `segment` (call finish() before starting another one).
  // Appends the samples whose windows are complete to `out`.
  void push(double t_s, const cv::Point3d& p, int segment, std::vector<MotionSample>& out);
  // Ends the segment: appends its remaining samples.
  void finish(std::vector<MotionSample>& out);

  static constexpr int kMaxSide = 32;
  static constexpr int kMinSide = 2;
  static constexpr int kMinFit = 5;

 private:
  struct Point {
    double t_s;
    cv::Point3d p;
  };
  static constexpr int kCapacity = 128;  // > 2 * kMaxSide + 1
  std::array<Point, kCapacity> ring_{};
  int begin_ = 0, size_ = 0;  // buffered points, oldest first
  int next_ = 0;              // index (from begin_) of the next sample to emit
  int total_ = 0;             // points pushed in this segment
  int segment_ = 0;
  double half_s_;

  const Point& at(int i) const { return ring_[(begin_ + i) % kCapacity]; }
  bool ready(int c) const;
  void emit(int c, int after_limit, std::vector<MotionSample>& out);
  void trim();
};

}  // namespace lapar
