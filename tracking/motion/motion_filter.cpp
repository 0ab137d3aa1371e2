#include "tracking/motion/motion_filter.h"

#include <algorithm>
#include <cmath>

#include "tracking/motion/motion_derivatives.h"

namespace lapar {
namespace {

// A velocity prior wide enough for any instrument (unit/s), so the first samples teach it.
constexpr double kInitialVelocityVariance = 1e6;

double axis(const cv::Point3d& p, int i) { return i == 0 ? p.x : (i == 1 ? p.y : p.z); }

}  // namespace

void KalmanCv::reset(const cv::Point3d& z) {
  for (int i = 0; i < 3; ++i) {
    x_[i][0] = axis(z, i);
    x_[i][1] = 0;
  }
  p_[0] = r_;
  p_[1] = 0;
  p_[2] = kInitialVelocityVariance;
  const double p_pred[3] = {p_[0], p_[1], p_[2]};
  push(0, p_pred);
}

cv::Point3d KalmanCv::update(double dt, const cv::Point3d& z) {
  // Predict: x = F x, P = F P F' + Q with F = [1 dt; 0 1] and, with T = 40 ms,
  // Q = q dt / T * diag(1, 1 / T^2): the thesis's Q = 0.1 I on (position, displacement per
  // sample) at 25 Hz, spread evenly over time.
  constexpr double kT = kProcessNoiseIntervalS;
  const double qk = q_ * dt / kT;
  const double p00 = p_[0] + 2 * dt * p_[1] + dt * dt * p_[2] + qk;
  const double p01 = p_[1] + dt * p_[2];
  const double p11 = p_[2] + qk / (kT * kT);
  const double p_pred[3] = {p00, p01, p11};
  // Correct with H = [1 0]: the gain is shared by the three axes.
  const double s = p00 + r_;
  const double k0 = p00 / s, k1 = p01 / s;
  for (int i = 0; i < 3; ++i) {
    const double pos = x_[i][0] + dt * x_[i][1];
    const double innovation = axis(z, i) - pos;
    x_[i][0] = pos + k0 * innovation;
    x_[i][1] += k1 * innovation;
  }
  p_[0] = (1 - k0) * p00;
  p_[1] = (1 - k0) * p01;
  p_[2] = p11 - k1 * p01;
  push(dt, p_pred);
  return position();
}

void KalmanCv::push(double dt, const double p_pred[3]) {
  if (!steps_) return;
  Step step;
  step.dt = dt;
  for (int i = 0; i < 3; ++i) {
    step.x[i][0] = x_[i][0];
    step.x[i][1] = x_[i][1];
    step.p[i] = p_[i];
    step.p_pred[i] = p_pred[i];
  }
  steps_->push_back(step);
}

namespace {

// Edge padding: a constant-velocity smoother pulls a curving path towards its chord where the
// data ends (0.1 mm over 0.2 s on a 30 mm circle at 0.2 Hz, tenfold jerk). So each end is
// extended by mirrored timestamps carrying a cubic fitted to the first (last) samples, and the
// smoother runs over the extended segment.
constexpr double kPadS = 0.2, kPadFitS = 0.6;

void padFront(const std::vector<double>& t, const std::vector<cv::Point3d>& z,
              std::vector<double>& pt, std::vector<cv::Point3d>& pz) {
  int fit_n = 0;
  while (fit_n < static_cast<int>(t.size()) && (t[fit_n] - t[0] <= kPadFitS || fit_n < 4)) ++fit_n;
  const Cubic3 cubic = fitCubic(t.data(), z.data(), fit_n, t[0]);
  for (size_t k = 1; k < t.size() && t[k] - t[0] <= kPadS; ++k) {
    pt.push_back(2 * t[0] - t[k]);
    pz.push_back(cubic.at(pt.back()));
  }
}

std::vector<cv::Point3d> smoothRaw(const std::vector<double>& t_s,
                                   const std::vector<cv::Point3d>& z, double q, double r);

}  // namespace

std::vector<cv::Point3d> smoothSegment(const std::vector<double>& t_s,
                                       const std::vector<cv::Point3d>& z, double q, double r) {
  if (t_s.size() < 4) return smoothRaw(t_s, z, q, r);
  std::vector<double> pt, rt;
  std::vector<cv::Point3d> pz, rz;
  padFront(t_s, z, pt, pz);
  std::reverse(pt.begin(), pt.end());
  std::reverse(pz.begin(), pz.end());
  const size_t front = pt.size();
  pt.insert(pt.end(), t_s.begin(), t_s.end());
  pz.insert(pz.end(), z.begin(), z.end());
  // The back pad is the front pad of the time-reversed segment.
  for (auto it = t_s.rbegin(); it != t_s.rend(); ++it) rt.push_back(-*it);
  rz.assign(z.rbegin(), z.rend());
  std::vector<double> bt;
  std::vector<cv::Point3d> bz;
  padFront(rt, rz, bt, bz);
  for (size_t k = 0; k < bt.size(); ++k) {
    pt.push_back(-bt[k]);
    pz.push_back(bz[k]);
  }
  const std::vector<cv::Point3d> smoothed = smoothRaw(pt, pz, q, r);
  return {smoothed.begin() + front, smoothed.begin() + front + z.size()};
}

namespace {

std::vector<cv::Point3d> smoothRaw(const std::vector<double>& t_s,
                                   const std::vector<cv::Point3d>& z, double q, double r) {
  const size_t n = z.size();
  std::vector<cv::Point3d> out(n);
  if (n == 0) return out;
  std::vector<KalmanCv::Step> steps;
  steps.reserve(n);
  KalmanCv filter(q, r);
  filter.record(&steps);
  filter.reset(z[0]);
  for (size_t k = 1; k < n; ++k) filter.update(t_s[k] - t_s[k - 1], z[k]);

  // RTS: x_s[k] = x_f[k] + C (x_s[k+1] - F x_f[k]), C = P_f[k] F' P_pred[k+1]^-1.
  double xs[3][2];
  for (int i = 0; i < 3; ++i) {
    xs[i][0] = steps[n - 1].x[i][0];
    xs[i][1] = steps[n - 1].x[i][1];
  }
  out[n - 1] = {xs[0][0], xs[1][0], xs[2][0]};
  for (size_t k = n - 1; k-- > 0;) {
    const KalmanCv::Step& f = steps[k];
    const KalmanCv::Step& next = steps[k + 1];
    const double dt = next.dt;
    // P_f F' = [p00 + dt p01, p01; p01 + dt p11, p11]
    const double a00 = f.p[0] + dt * f.p[1], a01 = f.p[1];
    const double a10 = f.p[1] + dt * f.p[2], a11 = f.p[2];
    const double b00 = next.p_pred[0], b01 = next.p_pred[1], b11 = next.p_pred[2];
    const double det = b00 * b11 - b01 * b01;
    const double i00 = b11 / det, i01 = -b01 / det, i11 = b00 / det;
    const double c00 = a00 * i00 + a01 * i01, c01 = a00 * i01 + a01 * i11;
    const double c10 = a10 * i00 + a11 * i01, c11 = a10 * i01 + a11 * i11;
    for (int i = 0; i < 3; ++i) {
      const double pred0 = f.x[i][0] + dt * f.x[i][1], pred1 = f.x[i][1];
      const double d0 = xs[i][0] - pred0, d1 = xs[i][1] - pred1;
      xs[i][0] = f.x[i][0] + c00 * d0 + c01 * d1;
      xs[i][1] = f.x[i][1] + c10 * d0 + c11 * d1;
    }
    out[k] = {xs[0][0], xs[1][0], xs[2][0]};
  }
  return out;
}

}  // namespace

}  // namespace lapar
