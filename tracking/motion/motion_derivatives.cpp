#include "tracking/motion/motion_derivatives.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace lapar {
namespace {

cv::Point3d lerp(const cv::Point3d& a, const cv::Point3d& b, double w) { return a + (b - a) * w; }
double lerp(double a, double b, double w) { return a + (b - a) * w; }

}  // namespace

cv::Point3d Cubic3::at(double t_s) const {
  const double u = (t_s - t_ref) / scale;
  return c[0] + u * (c[1] + u * (c[2] + u * c[3]));
}

cv::Point3d Cubic3::derivativeAtRef(int k) const {
  const double factorial[4] = {1, 1, 2, 6};
  return c[k] * (factorial[k] / std::pow(scale, k));
}

Cubic3 fitCubic(const double* t_s, const cv::Point3d* p, int n, double t_ref) {
  Cubic3 fit;
  fit.t_ref = t_ref;
  fit.scale = 0;
  for (int i = 0; i < n; ++i) fit.scale = std::max(fit.scale, std::abs(t_s[i] - t_ref));
  if (fit.scale <= 0) fit.scale = 1;
  // Normal equations in u = (t - t_ref) / scale, shared by the three axes.
  double pow_sums[7] = {};
  Eigen::Matrix<double, 4, 3> rhs = Eigen::Matrix<double, 4, 3>::Zero();
  for (int i = 0; i < n; ++i) {
    const double u = (t_s[i] - t_ref) / fit.scale;
    double uk = 1;
    for (int k = 0; k < 7; ++k, uk *= u) {
      pow_sums[k] += uk;
      if (k < 4) rhs.row(k) += uk * Eigen::RowVector3d(p[i].x, p[i].y, p[i].z);
    }
  }
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k) m(r, k) = pow_sums[r + k];
  const Eigen::Matrix<double, 4, 3> coef = m.ldlt().solve(rhs);
  for (int k = 0; k < 4; ++k) fit.c[k] = {coef(k, 0), coef(k, 1), coef(k, 2)};
  return fit;
}

MotionSample interpolate(const MotionSample& a, const MotionSample& b, double t_s) {
  const double span = b.t_s - a.t_s;
  const double w = span > 0 ? std::clamp((t_s - a.t_s) / span, 0.0, 1.0) : 0.0;
  MotionSample s = a;
  s.t_s = t_s;
  s.p = lerp(a.p, b.p, w);
  s.v = lerp(a.v, b.v, w);
  s.a = lerp(a.a, b.a, w);
  s.j = lerp(a.j, b.j, w);
  s.speed = lerp(a.speed, b.speed, w);
  s.acceleration = lerp(a.acceleration, b.acceleration, w);
  s.jerk = lerp(a.jerk, b.jerk, w);
  s.has_derivatives = a.has_derivatives && b.has_derivatives;
  return s;
}

void DerivativeWindow::push(double t_s, const cv::Point3d& p, int segment,
                            std::vector<MotionSample>& out) {
  segment_ = segment;
  ring_[(begin_ + size_) % kCapacity] = {t_s, p};
  ++size_;
  ++total_;
  while (next_ < size_ && ready(next_)) {
    emit(next_, size_ - 1, out);
    ++next_;
    trim();
  }
}

void DerivativeWindow::finish(std::vector<MotionSample>& out) {
  for (; next_ < size_; ++next_) emit(next_, size_ - 1, out);
  begin_ = size_ = next_ = total_ = 0;
}

// The samples before c that the window takes (time window, at least kMinSide where they exist).
static int beforeCount(double half_s, double t_c, int c, const auto& at) {
  int n = 0;
  while (n < c && n < DerivativeWindow::kMaxSide && t_c - at(c - n - 1).t_s <= half_s) ++n;
  return std::max(n, std::min(c, DerivativeWindow::kMinSide));
}

bool DerivativeWindow::ready(int c) const {
  const int after = size_ - 1 - c;
  if (after >= kMaxSide) return true;
  const double t_c = at(c).t_s;
  const int before = beforeCount(half_s_, t_c, c, [this](int i) { return at(i); });
  const int need_after = std::max(kMinSide, kMinFit - 1 - before);
  return after >= need_after && at(size_ - 1).t_s - t_c > half_s_;
}

void DerivativeWindow::emit(int c, int last, std::vector<MotionSample>& out) {
  const double t_c = at(c).t_s;
  int lo = c - beforeCount(half_s_, t_c, c, [this](int i) { return at(i); });
  int hi = c;
  while (hi < last && hi - c < kMaxSide && at(hi + 1).t_s - t_c <= half_s_) ++hi;
  while (hi < last && hi - c < kMinSide) ++hi;
  while (hi - lo + 1 < kMinFit && hi < last) ++hi;  // after side first, as ready() assumes
  while (hi - lo + 1 < kMinFit && lo > 0) --lo;

  MotionSample s;
  s.t_s = t_c;
  s.p = at(c).p;
  s.segment = segment_;
  const int n = hi - lo + 1;
  if (n >= 4) {
    double t[2 * kMaxSide + 1];
    cv::Point3d p[2 * kMaxSide + 1];
    for (int i = lo; i <= hi; ++i) t[i - lo] = at(i).t_s, p[i - lo] = at(i).p;
    const Cubic3 fit = fitCubic(t, p, n, t_c);
    s.v = fit.derivativeAtRef(1);
    s.a = fit.derivativeAtRef(2);
    s.j = fit.derivativeAtRef(3);
    s.speed = norm(s.v);
    s.acceleration = norm(s.a);
    s.jerk = norm(s.j);
    s.has_derivatives = true;
  }
  out.push_back(s);
}

void DerivativeWindow::trim() {
  while (next_ > kMaxSide) {
    begin_ = (begin_ + 1) % kCapacity;
    --size_;
    --next_;
  }
}

}  // namespace lapar
