#include "bench/eval_anchors_tissue.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "media/geometry.h"

namespace lapar {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;
const cv::Scalar kFloor(22, 20, 20);  // beyond the texture: the dark box floor

double breath(double t_s, double period_s) {
  // Inhale and exhale; zero at t = 0, so that the first frame is the undeformed tissue.
  return 0.5 * (1 - std::cos(kTwoPi * t_s / period_s));
}

}  // namespace

cv::Point2d Breathing::displacement(const cv::Point2d& u, double t_s) const {
  const double a = amplitude_px * breath(t_s, period_s), k = kTwoPi / wavelength_px;
  return {a * std::sin(k * u.y + phase[0]) * std::cos(0.7 * k * u.x + phase[1]),
          a * std::sin(k * u.x + phase[2]) * std::cos(0.8 * k * u.y + phase[3])};
}

cv::Point2d Breathing::shownAt(const cv::Point2d& u0, double t_s) const {
  // u = u0 - d(u): a contraction (the field's gradient is far below 1), so a few rounds do.
  cv::Point2d u = u0;
  for (int i = 0; i < 8; ++i) u = u0 - displacement(u, t_s);
  return u;
}

std::vector<Specular> makeSpeculars(const std::vector<cv::Point2d>& anchor_points,
                                    double anchor_radius_px, cv::Size frame, uint64_t seed) {
  cv::RNG rng(seed);
  std::vector<Specular> out;
  const double anchor_area = std::numbers::pi * anchor_radius_px * anchor_radius_px;
  auto blob = [&](const cv::Point2d& centre) {
    Specular s;
    s.centre = centre;
    const double area = rng.uniform(0.05, 0.15) * anchor_area;  // two per anchor: 10-30 %
    const double elongation = rng.uniform(1.0, 2.5);
    s.axes = {std::sqrt(area / std::numbers::pi * elongation),
              std::sqrt(area / std::numbers::pi / elongation)};
    s.angle_rad = rng.uniform(0.0, std::numbers::pi);
    s.period_s = rng.uniform(0.4, 1.6);
    s.phase = rng.uniform(0.0, kTwoPi);
    out.push_back(s);
  };
  for (const auto& p : anchor_points)
    for (int i = 0; i < 2; ++i) {
      const double a = rng.uniform(0.0, kTwoPi), r = rng.uniform(0.0, 0.7) * anchor_radius_px;
      blob(p + cv::Point2d(r * std::cos(a), r * std::sin(a)));
    }
  for (size_t i = 0; i < 2 * anchor_points.size(); ++i)
    blob({rng.uniform(0.0, double(frame.width)), rng.uniform(0.0, double(frame.height))});
  return out;
}

void paintSpeculars(cv::Mat& bgr, const std::vector<Specular>& speculars, double t_s) {
  CV_Assert(bgr.type() == CV_8UC3);
  for (const auto& s : speculars) {
    // Flicker: on for part of each period, growing and shrinking (a wet surface and the light).
    const double on = std::clamp(0.3 + std::sin(kTwoPi * t_s / s.period_s + s.phase), 0.0, 1.0);
    if (on <= 0.05) continue;
    const double ax = s.axes.width * std::sqrt(on), ay = s.axes.height * std::sqrt(on);
    const double reach = 1.6 * std::max(ax, ay);
    const cv::Rect box = cv::Rect(cvFloor(s.centre.x - reach), cvFloor(s.centre.y - reach),
                                  cvCeil(2 * reach) + 1, cvCeil(2 * reach) + 1) &
                         cv::Rect(0, 0, bgr.cols, bgr.rows);
    const double co = std::cos(s.angle_rad), si = std::sin(s.angle_rad);
    for (int y = box.y; y < box.y + box.height; ++y)
      for (int x = box.x; x < box.x + box.width; ++x) {
        const double dx = x - s.centre.x, dy = y - s.centre.y;
        const double u = (co * dx + si * dy) / ax, v = (-si * dx + co * dy) / ay;
        const double r2 = u * u + v * v;
        // Saturated inside the ellipse, a soft rim out to 1.6 of it.
        const double alpha = r2 <= 1 ? 1.0 : std::max(0.0, 1 - (std::sqrt(r2) - 1) / 0.6);
        if (alpha <= 0) continue;
        cv::Vec3b& px = bgr.at<cv::Vec3b>(y, x);
        const cv::Vec3d white(250, 253, 255);
        for (int c = 0; c < 3; ++c)
          px[c] = cv::saturate_cast<uchar>(px[c] * (1 - alpha) + white[c] * alpha);
      }
  }
}

void applyVignette(cv::Mat& bgr, double strength) {
  if (strength <= 1e-3) return;
  const double cx = (bgr.cols - 1) / 2.0, cy = (bgr.rows - 1) / 2.0;
  const double corner2 = cx * cx + cy * cy;
  for (int y = 0; y < bgr.rows; ++y) {
    cv::Vec3b* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      const double f = 1 - strength * ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / corner2;
      for (int c = 0; c < 3; ++c) row[x][c] = cv::saturate_cast<uchar>(row[x][c] * f);
    }
  }
}

cv::Mat viewTexture(const cv::Mat& texture, const cv::Matx33d& texture_to_frame,
                    const Breathing& breathing, double t_s, cv::Size frame, bool mirror) {
  const int border = mirror ? cv::BORDER_REFLECT_101 : cv::BORDER_CONSTANT;
  cv::Mat out;
  if (!breathing.active() || breath(t_s, breathing.period_s) < 1e-6) {
    cv::warpPerspective(texture, out, texture_to_frame, frame, cv::INTER_LINEAR, border, kFloor);
    return out;
  }
  const cv::Matx33d to_texture = texture_to_frame.inv();
  cv::Mat map(frame, CV_32FC2);
  for (int y = 0; y < frame.height; ++y) {
    cv::Vec2f* row = map.ptr<cv::Vec2f>(y);
    for (int x = 0; x < frame.width; ++x) {
      const cv::Point2d u = applyHomography(to_texture, cv::Point2d(x, y));
      const cv::Point2d sample = u + breathing.displacement(u, t_s);
      row[x] = cv::Vec2f(static_cast<float>(sample.x), static_cast<float>(sample.y));
    }
  }
  cv::remap(texture, out, map, cv::noArray(), cv::INTER_LINEAR, border, kFloor);
  return out;
}

cv::Mat motionBlurred(const std::function<cv::Mat(double)>& view,
                      const std::function<cv::Matx33d(double)>& homography_at, double t_s,
                      double shutter_s, cv::Size frame, int max_samples) {
  // How far the fastest frame point travels while the shutter is open.
  const cv::Matx33d a = homography_at(t_s - shutter_s / 2), b = homography_at(t_s + shutter_s / 2);
  const cv::Matx33d a_to_b = b * a.inv();
  double travel = 0;
  for (const cv::Point2d p : {cv::Point2d(0, 0), cv::Point2d(frame.width, 0),
                              cv::Point2d(0, frame.height), cv::Point2d(frame.width, frame.height),
                              cv::Point2d(frame.width / 2.0, frame.height / 2.0)})
    travel = std::max(travel, cv::norm(applyHomography(a_to_b, p) - p));
  const int samples = std::clamp(static_cast<int>(std::ceil(travel)), 1, max_samples);
  if (samples == 1) return view(t_s);
  cv::Mat sum = cv::Mat::zeros(frame, CV_32FC3);
  for (int i = 0; i < samples; ++i) {
    const double t = t_s + shutter_s * ((i + 0.5) / samples - 0.5);
    cv::accumulate(view(t), sum);
  }
  cv::Mat out;
  sum.convertTo(out, CV_8UC3, 1.0 / samples);
  return out;
}

}  // namespace lapar
