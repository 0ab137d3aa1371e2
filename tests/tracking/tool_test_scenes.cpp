#include "tests/tracking/tool_test_scenes.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

namespace lapar::test {
namespace {

constexpr int kShift = 4;  // fillPoly fractional bits: sub-pixel vertices

cv::Point fixedPoint(const cv::Point2d& p) {
  // Pixel centres are at integers; fillPoly's vertices are too, so no half-pixel shift.
  return {static_cast<int>(std::lround(p.x * (1 << kShift))),
          static_cast<int>(std::lround(p.y * (1 << kShift)))};
}

cv::Point2d unit(const cv::Point2d& v) { return v * (1.0 / std::hypot(v.x, v.y)); }

}  // namespace

void fillQuad(cv::Mat& image, const std::vector<cv::Point2d>& corners, const cv::Scalar& bgr) {
  std::vector<cv::Point> pts;
  for (const auto& c : corners) pts.push_back(fixedPoint(c));
  cv::fillPoly(image, std::vector<std::vector<cv::Point>>{pts}, bgr, cv::LINE_AA, kShift);
}

cv::Mat tissue(cv::Size size, uint64_t seed) {
  cv::Mat image(size, CV_8UC3, cv::Scalar(70, 85, 175));
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> x(0, size.width - 1), y(0, size.height - 1), r(3, 14);
  std::uniform_int_distribution<int> shade(-30, 30);
  for (int i = 0; i < size.area() / 400; ++i) {
    const int s = shade(rng);
    cv::circle(image, {x(rng), y(rng)}, r(rng), cv::Scalar(70 + s / 2, 85 + s, 175 + s), -1,
               cv::LINE_AA);
  }
  cv::Mat noise(size, CV_8UC3);
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(4));
  cv::theRNG().state = seed;
  cv::add(image, noise, image, cv::noArray(), CV_8UC3);
  cv::GaussianBlur(image, image, cv::Size(3, 3), 0);
  return image;
}

cv::Point2d neckOf(const DrawnTool& t) { return t.tip + unit(t.trocar - t.tip) * t.jaw_px; }

DrawnTool bandedTool(const cv::Point2d& tip, const cv::Point2d& trocar, const cv::Scalar& band) {
  DrawnTool t;
  t.tip = tip;
  t.trocar = trocar;
  t.band = band;
  t.band_px = 36;
  return t;
}

cv::Point2d bandCentre(const DrawnTool& t) {
  return neckOf(t) + unit(t.trocar - t.tip) * (t.band_px / 2);
}

void drawTool(cv::Mat& image, const DrawnTool& t) {
  const cv::Point2d along = unit(t.trocar - t.tip), across(-along.y, along.x);
  const cv::Point2d neck = neckOf(t);
  const double r = t.width_px / 2;
  const double turn = t.shaft_turn_deg * 3.14159265358979323846 / 180;
  const cv::Point2d shaft =
      neck + (along * std::cos(turn) + across * std::sin(turn)) * cv::norm(t.trocar - neck);
  const cv::Point2d shaft_dir = unit(shaft - neck);
  const cv::Point2d shaft_side(-shaft_dir.y, shaft_dir.x);
  fillQuad(image,
           {neck + shaft_side * r, shaft + shaft_side * r, shaft - shaft_side * r,
            neck - shaft_side * r},
           cv::Scalar(38, 36, 34));
  if (t.opening_deg <= 0) {
    // Closed jaws: grey metal tapering from the shaft's width to a third of it.
    fillQuad(image,
             {neck + across * (0.8 * r), t.tip + across * (0.3 * r), t.tip - across * (0.3 * r),
              neck - across * (0.8 * r)},
             cv::Scalar(170, 168, 165));
  } else {
    // Open jaws: two blades pivoting at the neck, each jaw_px long, tapering to a point.
    const double a = t.opening_deg * 3.14159265358979323846 / 180;
    for (double sign : {-1.0, 1.0}) {
      const cv::Point2d dir = -along * std::cos(a) + across * (sign * std::sin(a));
      const cv::Point2d side(-dir.y, dir.x);
      const cv::Point2d end = neck + dir * t.jaw_px;
      fillQuad(image,
               {neck + side * (0.4 * r), end + side * (0.15 * r), end - side * (0.15 * r),
                neck - side * (0.4 * r)},
               cv::Scalar(170, 168, 165));
    }
  }
  if (t.band) {
    const cv::Point2d end = neck + along * t.band_px;
    fillQuad(image, {neck + across * r, end + across * r, end - across * r, neck - across * r},
             *t.band);
  }
}

}  // namespace lapar::test
