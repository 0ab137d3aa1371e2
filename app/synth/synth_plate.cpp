// The synthetic training plate: a tissue-like pad (multi-scale noise, blotches, vessels, fine
// speckle, so corner detectors find texture at every scale) with a printed pattern-cutting
// target (two concentric circles, 50 mm across) and a grid of registration dots.
#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

#include "app/synth/synth_scene.h"

namespace lapar {
namespace {

// Fractal value noise in [0, 1]: random grids of increasing resolution, smoothly upsampled.
cv::Mat fractalNoise(cv::Size size, std::mt19937_64& rng, int octaves, int base_cells) {
  cv::Mat sum = cv::Mat::zeros(size, CV_32F);
  std::uniform_real_distribution<float> uniform(0.f, 1.f);
  float amplitude = 1.f, total = 0.f;
  for (int o = 0; o < octaves; ++o) {
    const int cells = base_cells << o;
    cv::Mat grid(std::max(2, cells * size.height / size.width), cells, CV_32F);
    for (auto it = grid.begin<float>(); it != grid.end<float>(); ++it) *it = uniform(rng);
    cv::Mat up;
    cv::resize(grid, up, size, 0, 0, cv::INTER_CUBIC);
    sum += amplitude * up;
    total += amplitude;
    amplitude *= 0.55f;
  }
  return sum / total;
}

cv::Point randomPoint(std::mt19937_64& rng, cv::Size size) {
  std::uniform_int_distribution<int> x(0, size.width - 1), y(0, size.height - 1);
  return {x(rng), y(rng)};
}

void drawVessels(cv::Mat& rgba, std::mt19937_64& rng, int count, double px_per_mm) {
  std::uniform_real_distribution<double> angle(0, 2 * CV_PI), turn(-0.35, 0.35);
  std::uniform_real_distribution<double> width(0.15, 0.6), shade(0.0, 1.0);
  for (int v = 0; v < count; ++v) {
    cv::Point2d p = randomPoint(rng, rgba.size());
    double heading = angle(rng);
    const double w = width(rng) * px_per_mm;
    const bool vein = shade(rng) < 0.3;
    const cv::Scalar colour = vein ? cv::Scalar(105, 70, 125, 255) : cv::Scalar(125, 28, 38, 255);
    std::vector<cv::Point> path;
    for (int s = 0; s < 60; ++s) {
      path.emplace_back(cvRound(p.x), cvRound(p.y));
      heading += turn(rng);
      p += cv::Point2d(std::cos(heading), std::sin(heading)) * (1.5 * px_per_mm);
    }
    cv::polylines(rgba, path, false, colour, std::max(1, cvRound(w)), cv::LINE_AA);
  }
}

void drawBlotches(cv::Mat& rgba, std::mt19937_64& rng, int count, double px_per_mm) {
  std::uniform_real_distribution<double> radius(0.5, 6.0), angle(0, 180), tone(-1, 1);
  for (int b = 0; b < count; ++b) {
    const cv::Point c = randomPoint(rng, rgba.size());
    const double r = radius(rng) * px_per_mm;
    const double t = tone(rng);
    // Fatty yellow patches, dark haematoma-like spots and pale scars.
    const cv::Scalar colour = t > 0.6    ? cv::Scalar(228, 196, 140, 255)
                              : t < -0.5 ? cv::Scalar(120, 45, 50, 255)
                                         : cv::Scalar(222, 150, 140, 255);
    cv::ellipse(rgba, c, cv::Size(cvRound(r), cvRound(r * 0.6)), angle(rng), 0, 360, colour,
                cv::FILLED, cv::LINE_AA);
  }
}

void drawSpeckle(cv::Mat& rgba, std::mt19937_64& rng, int count) {
  std::uniform_int_distribution<int> size(1, 3), tone(0, 1);
  for (int i = 0; i < count; ++i) {
    const cv::Point p = randomPoint(rng, rgba.size());
    const cv::Scalar c = tone(rng) ? cv::Scalar(250, 225, 220, 255) : cv::Scalar(70, 20, 25, 255);
    cv::circle(rgba, p, size(rng), c, cv::FILLED, cv::LINE_AA);
  }
}

void drawPrintedPattern(cv::Mat& rgba, double px_per_mm) {
  const cv::Scalar ink(22, 20, 26, 255);
  const cv::Point2d centre(rgba.cols / 2.0, rgba.rows / 2.0);
  const int shift = 4;  // sub-pixel drawing
  auto fixed = [&](cv::Point2d p) {
    return cv::Point(cvRound(p.x * (1 << shift)), cvRound(p.y * (1 << shift)));
  };
  const int line = std::max(1, cvRound(0.6 * px_per_mm));
  for (const double r_mm : {25.0, 23.0})
    cv::circle(rgba, fixed(centre), cvRound(r_mm * px_per_mm * (1 << shift)), ink, line,
               cv::LINE_AA, shift);
  // Registration dots every 15 mm, outside the cutting circle.
  const double step = 15.0 * px_per_mm;
  for (double y = step / 2; y < rgba.rows; y += step) {
    for (double x = step / 2; x < rgba.cols; x += step) {
      if (cv::norm(cv::Point2d(x, y) - centre) < 30 * px_per_mm) continue;
      cv::circle(rgba, fixed({x, y}), cvRound(0.7 * px_per_mm * (1 << shift)), ink, cv::FILLED,
                 cv::LINE_AA, shift);
    }
  }
}

}  // namespace

cv::Mat makePlateTexture(const PlateSpec& plate, uint64_t seed) {
  std::mt19937_64 rng(seed * 7919 + 17);
  const cv::Size size(plate.width_px, plate.height_px);
  const double px_per_mm = 1.0 / plate.mmPerPx();
  const cv::Mat coarse = fractalNoise(size, rng, 6, 6);
  const cv::Mat fine = fractalNoise(size, rng, 3, 160);
  cv::Mat rgba(size, CV_8UC4);
  for (int y = 0; y < size.height; ++y) {
    const float* c = coarse.ptr<float>(y);
    const float* f = fine.ptr<float>(y);
    cv::Vec4b* out = rgba.ptr<cv::Vec4b>(y);
    for (int x = 0; x < size.width; ++x) {
      const float light = 0.55f + 0.6f * c[x] + 0.35f * (f[x] - 0.5f);
      const float warm = c[x] - 0.5f;
      out[x] = cv::Vec4b(cv::saturate_cast<uchar>((190 + 40 * warm) * light),
                         cv::saturate_cast<uchar>((105 - 25 * warm) * light),
                         cv::saturate_cast<uchar>((100 - 20 * warm) * light), 255);
    }
  }
  // Blotches are translucent so the pad keeps its mottled base under them.
  cv::Mat blotches = rgba.clone();
  drawBlotches(blotches, rng, 700, px_per_mm);
  cv::GaussianBlur(blotches, blotches, cv::Size(0, 0), 0.25 * px_per_mm);
  cv::addWeighted(rgba, 0.45, blotches, 0.55, 0.0, rgba);
  drawVessels(rgba, rng, 70, px_per_mm);
  drawSpeckle(rgba, rng, 8000);
  drawPrintedPattern(rgba, px_per_mm);
  cv::GaussianBlur(rgba, rgba, cv::Size(0, 0), 0.6);
  return rgba;
}

cv::Mat makeGlintMask(const PlateSpec& plate, uint64_t seed) {
  // Half the plate texture's resolution is plenty for spots of a few pixels.
  const double px_per_mm = 0.5 / plate.mmPerPx();
  cv::Mat mask = cv::Mat::zeros(cvRound(plate.height_mm * px_per_mm),
                                cvRound(plate.width_mm * px_per_mm), CV_8UC1);
  std::mt19937_64 rng(seed * 104729 + 3);
  std::uniform_real_distribution<double> radius_mm(0.15, 0.5), level(0.5, 1.0);
  const int spots = static_cast<int>(plate.width_mm * plate.height_mm / (1.5 * 1.5) * 0.22);
  for (int i = 0; i < spots; ++i) {
    const cv::Point c = randomPoint(rng, mask.size());
    cv::circle(mask, c, std::max(1, cvRound(radius_mm(rng) * px_per_mm)),
               cv::Scalar(255 * level(rng)), cv::FILLED, cv::LINE_AA);
  }
  cv::GaussianBlur(mask, mask, cv::Size(0, 0), 0.15 * px_per_mm);
  return mask;
}

}  // namespace lapar
