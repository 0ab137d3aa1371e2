#include "tracking/anchor/anchor_region.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "media/error.h"

namespace lapar {

MotionModel parseMotionModel(const std::string& name) {
  if (name == "homography") return MotionModel::kHomography;
  if (name == "similarity") return MotionModel::kSimilarity;
  if (name == "translation") return MotionModel::kTranslation;
  throw UsageError("unknown motion model '" + name +
                   "': expected homography, similarity or translation");
}

std::string toString(MotionModel model) {
  switch (model) {
    case MotionModel::kHomography: return "homography";
    case MotionModel::kSimilarity: return "similarity";
    case MotionModel::kTranslation: return "translation";
  }
  return "unknown";
}

int minimalSampleSize(MotionModel model) {
  switch (model) {
    case MotionModel::kHomography: return 4;
    case MotionModel::kSimilarity: return 2;
    case MotionModel::kTranslation: return 1;
  }
  return 4;
}

AnchorRegion pointRegion(const cv::Point2d& centre, double radius_px) {
  if (!(radius_px > 0)) throw UsageError("an anchor's radius must be positive");
  AnchorRegion region;
  region.shape = RegionShape::kPoint;
  region.point = centre;
  constexpr int kSides = 32;
  for (int i = 0; i < kSides; ++i) {
    const double a = 2 * std::numbers::pi * i / kSides;
    region.outline.emplace_back(centre.x + radius_px * std::cos(a),
                                centre.y + radius_px * std::sin(a));
  }
  return region;
}

AnchorRegion rectRegion(const cv::Rect2d& rect) {
  if (!(rect.width > 0 && rect.height > 0))
    throw UsageError("an anchor's rectangle needs a positive width and height");
  AnchorRegion region;
  region.shape = RegionShape::kRect;
  // Outer pixel edges, as DrawList's pixelRectCorners.
  const double x0 = rect.x - 0.5, y0 = rect.y - 0.5;
  region.outline = {{x0, y0}, {x0 + rect.width, y0}, {x0 + rect.width, y0 + rect.height},
                    {x0, y0 + rect.height}};
  region.point = polygonCentroid(region.outline);
  return region;
}

AnchorRegion polygonRegion(const std::vector<cv::Point2d>& points) {
  if (points.size() < 3) throw UsageError("an anchor's polygon needs at least 3 points");
  const cv::Rect2d box = boundingBox(points);
  // "No area": less than a pixel's worth, or a sliver against its own size.
  const double area = std::abs(signedArea(points));
  if (area < 1.0 || area < 1e-3 * box.width * box.height)
    throw UsageError("an anchor's polygon has no area (its points are collinear or repeated)");
  AnchorRegion region;
  region.shape = RegionShape::kPolygon;
  region.outline = points;
  region.point = polygonCentroid(points);
  return region;
}

double signedArea(const std::vector<cv::Point2d>& polygon) {
  double twice = 0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const cv::Point2d& a = polygon[i];
    const cv::Point2d& b = polygon[(i + 1) % polygon.size()];
    twice += a.x * b.y - b.x * a.y;
  }
  return twice / 2;
}

cv::Point2d polygonCentroid(const std::vector<cv::Point2d>& polygon) {
  const double area = signedArea(polygon);
  if (std::abs(area) < 1e-9) {
    cv::Point2d mean;
    for (const auto& p : polygon) mean += p;
    return polygon.empty() ? mean : mean * (1.0 / polygon.size());
  }
  cv::Point2d c;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const cv::Point2d& a = polygon[i];
    const cv::Point2d& b = polygon[(i + 1) % polygon.size()];
    const double cross = a.x * b.y - b.x * a.y;
    c += (a + b) * cross;
  }
  return c * (1.0 / (6 * area));
}

cv::Rect2d boundingBox(const std::vector<cv::Point2d>& points) {
  if (points.empty()) return {};
  double x0 = points[0].x, x1 = x0, y0 = points[0].y, y1 = y0;
  for (const auto& p : points) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  return {x0, y0, x1 - x0, y1 - y0};
}

std::vector<cv::Point2d> scaledAbout(const std::vector<cv::Point2d>& polygon,
                                     const cv::Point2d& centre, double factor) {
  std::vector<cv::Point2d> out;
  out.reserve(polygon.size());
  for (const auto& p : polygon) out.push_back(centre + (p - centre) * factor);
  return out;
}

std::vector<cv::Point2d> grownToAtLeast(const AnchorRegion& region, double min_extent_px) {
  const cv::Rect2d box = boundingBox(region.outline);
  const double extent = std::min(box.width, box.height);
  if (extent >= min_extent_px || extent <= 0) return region.outline;
  return scaledAbout(region.outline, region.point, min_extent_px / extent);
}

double fractionInside(const std::vector<cv::Point2d>& polygon, cv::Size size) {
  const double area = std::abs(signedArea(polygon));
  if (area <= 0 || size.area() <= 0) return 0.0;
  const cv::Rect2d box = boundingBox(polygon);
  // Rasterise the polygon on a grid of about 64 x 64 cells over its bounding box.
  const double cell = std::max(std::max(box.width, box.height) / 64.0, 1e-6);
  const int cols = static_cast<int>(std::ceil(box.width / cell)) + 1;
  const int rows = static_cast<int>(std::ceil(box.height / cell)) + 1;
  cv::Mat mask = cv::Mat::zeros(rows, cols, CV_8U);
  std::vector<cv::Point> pts;
  for (const auto& p : polygon)
    pts.emplace_back(cvRound((p.x - box.x) / cell * 16), cvRound((p.y - box.y) / cell * 16));
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{pts}, 255, cv::LINE_8, 4);
  int in = 0, total = 0;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      if (!mask.at<uchar>(r, c)) continue;
      ++total;
      const double x = box.x + c * cell, y = box.y + r * cell;
      if (x >= -0.5 && y >= -0.5 && x <= size.width - 0.5 && y <= size.height - 0.5) ++in;
    }
  return total ? static_cast<double>(in) / total : 0.0;
}

}  // namespace lapar
