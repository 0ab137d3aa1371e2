#include "lesson/draw/draw_list.h"

#include <algorithm>
#include <cmath>

namespace lapar {
namespace {

cv::Rect2f boundsOfPoints(const cv::Point2f* points, size_t count, float margin) {
  if (count == 0) return {};
  float x0 = points[0].x, x1 = points[0].x, y0 = points[0].y, y1 = points[0].y;
  for (size_t i = 1; i < count; ++i) {
    x0 = std::min(x0, points[i].x);
    x1 = std::max(x1, points[i].x);
    y0 = std::min(y0, points[i].y);
    y1 = std::max(y1, points[i].y);
  }
  return {x0 - margin, y0 - margin, x1 - x0 + 2 * margin, y1 - y0 + 2 * margin};
}

struct BoundsVisitor {
  cv::Rect2f operator()(const QuadItem& quad) const {
    // One pixel of margin for the anti-aliased edge.
    return boundsOfPoints(quad.corners.data(), quad.corners.size(), 1.0f);
  }
  cv::Rect2f operator()(const PolylineItem& line) const {
    // Miter joins can reach further than half the width; the renderer limits them to 2x.
    return boundsOfPoints(line.points.data(), line.points.size(), line.width_px * 2.0f + 1.0f);
  }
  cv::Rect2f operator()(const TextItem&) const { return {}; }
  cv::Rect2f operator()(const ModelItem&) const { return {}; }
  cv::Rect2f operator()(const RectItem& rect) const {
    return {rect.rect.x - 1, rect.rect.y - 1, rect.rect.width + 2, rect.rect.height + 2};
  }
};

}  // namespace

cv::Rect2f itemBounds(const DrawItem& item) { return std::visit(BoundsVisitor{}, item); }

std::array<cv::Point2f, 4> rectCorners(const cv::Rect2f& rect) {
  return {cv::Point2f(rect.x, rect.y), cv::Point2f(rect.x + rect.width, rect.y),
          cv::Point2f(rect.x + rect.width, rect.y + rect.height),
          cv::Point2f(rect.x, rect.y + rect.height)};
}

std::array<cv::Point2f, 4> pixelRectCorners(int x, int y, int w, int h) {
  return rectCorners(cv::Rect2f(x - 0.5f, y - 0.5f, static_cast<float>(w), static_cast<float>(h)));
}

}  // namespace lapar
