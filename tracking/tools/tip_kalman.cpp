#include "tracking/tools/tip_kalman.h"

#include <opencv2/core.hpp>  // Matx::inv is defined in operations.hpp

#include <algorithm>

namespace lapar {

TipKalman::TipKalman(TipKalmanParams params, double px_per_mm)
    : params_(params), px_per_mm_(px_per_mm) {
  init({0, 0});
}

void TipKalman::init(const cv::Point2d& tip_px) {
  x_ = {tip_px.x, tip_px.y, 0, 0};
  const double r = params_.r * px_per_mm_ * px_per_mm_;
  const double v = params_.initial_speed_sigma_mm_s * px_per_mm_;
  p_ = cv::Matx44d::diag({r, r, v * v, v * v});
}

void TipKalman::setVelocity(const cv::Point2d& v) {
  x_(2) = v.x;
  x_(3) = v.y;
}

void TipKalman::predict(double dt_s) {
  dt_s = std::max(dt_s, 0.0);
  const cv::Matx44d f(1, 0, dt_s, 0, 0, 1, 0, dt_s, 0, 0, 1, 0, 0, 0, 0, 1);
  x_ = f * x_;
  // Q = q I per 25 Hz sample on (position mm, velocity mm/sample), in px and px/s here.
  const double samples = dt_s * kSampleRateHz;
  const double qp = params_.q * px_per_mm_ * px_per_mm_ * samples;
  const double qv = qp * kSampleRateHz * kSampleRateHz;
  p_ = f * p_ * f.t() + cv::Matx44d::diag({qp, qp, qv, qv});
}

cv::Matx22d TipKalman::innovationCovariance(double r_scale) const {
  const double r = params_.r * px_per_mm_ * px_per_mm_ * r_scale;
  return {p_(0, 0) + r, p_(0, 1), p_(1, 0), p_(1, 1) + r};
}

double TipKalman::mahalanobis2(const cv::Point2d& z, double r_scale) const {
  const cv::Vec2d d(z.x - x_(0), z.y - x_(1));
  const cv::Matx22d s = innovationCovariance(r_scale);
  return (d.t() * s.inv() * d)(0);
}

void TipKalman::update(const cv::Point2d& z, double r_scale) {
  const double r = measurementNoisePx2() * r_scale;
  update(z, cv::Matx22d(r, 0, 0, r));
}

void TipKalman::update(const cv::Point2d& z, const cv::Matx22d& r_px) {
  const cv::Matx22d s(p_(0, 0) + r_px(0, 0), p_(0, 1) + r_px(0, 1), p_(1, 0) + r_px(1, 0),
                      p_(1, 1) + r_px(1, 1));
  // K = P H^T S^-1, with H selecting the position.
  const cv::Matx<double, 4, 2> pht(p_(0, 0), p_(0, 1), p_(1, 0), p_(1, 1), p_(2, 0), p_(2, 1),
                                   p_(3, 0), p_(3, 1));
  const cv::Matx<double, 4, 2> k = pht * s.inv();
  const cv::Vec2d innovation(z.x - x_(0), z.y - x_(1));
  x_ += k * innovation;
  cv::Matx44d kh = cv::Matx44d::zeros();
  for (int r = 0; r < 4; ++r) kh(r, 0) = k(r, 0), kh(r, 1) = k(r, 1);
  p_ = (cv::Matx44d::eye() - kh) * p_;
  p_ = (p_ + p_.t()) * 0.5;  // keep it symmetric against rounding
}

}  // namespace lapar
