#pragma once
// TipKalman: a constant-velocity Kalman filter for one instrument tip in the image, state
// (x, y, vx, vy). Its noise follows the thesis (ch. V): process noise Q = q I and measurement
// noise R = r I per 25 Hz sample, q = 0.1 and r = 0.49 mm² by default; in the image both are
// scaled by (pixels per mm)², and Q by the time step in 25 Hz samples, so a 30 or 60 fps video
// gets the same filter in physical terms.
//
// Expected usage:
//   TipKalman k(params, px_per_mm);
//   k.init(first_tip_px);
//   k.predict(dt_s);  double d2 = k.mahalanobis2(z);  k.update(z);
//
// It does NOT associate detections with tracks (ToolTracker does) and knows nothing of
// occlusion; update's r_scale lets a caller trust a weaker measurement less.

#include <opencv2/core/matx.hpp>
#include <opencv2/core/types.hpp>

namespace lapar {

struct TipKalmanParams {
  double q = 0.1;   // process noise per 25 Hz sample (mm²)
  double r = 0.49;  // measurement noise (mm²): calibration 0.35 + fluctuation 0.14 (ch. V)
  double initial_speed_sigma_mm_s = 150;  // velocity uncertainty of a new track
};

class TipKalman {
 public:
  static constexpr double kSampleRateHz = 25.0;  // the thesis's tracker rate

  explicit TipKalman(TipKalmanParams params = {}, double px_per_mm = 1.0);

  void init(const cv::Point2d& tip_px);
  void setVelocity(const cv::Point2d& velocity_px_s);  // keeps its uncertainty
  void predict(double dt_s);
  void update(const cv::Point2d& measured_px, double r_scale = 1.0);
  // A measurement with its own noise (px²), e.g. one that knows only one direction well.
  void update(const cv::Point2d& measured_px, const cv::Matx22d& r_px);
  double measurementNoisePx2() const { return params_.r * px_per_mm_ * px_per_mm_; }

  cv::Point2d position() const { return {x_(0), x_(1)}; }
  cv::Vec2d velocityPxS() const { return {x_(2), x_(3)}; }
  // H P H^T + R: the spread of the next measurement around position().
  cv::Matx22d innovationCovariance(double r_scale = 1.0) const;
  double mahalanobis2(const cv::Point2d& measured_px, double r_scale = 1.0) const;
  const cv::Matx44d& covariance() const { return p_; }

 private:
  TipKalmanParams params_;
  double px_per_mm_;
  cv::Vec4d x_;     // position px, velocity px/s
  cv::Matx44d p_;
};

}  // namespace lapar
