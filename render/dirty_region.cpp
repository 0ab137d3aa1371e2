#include "render/dirty_region.h"

#include <algorithm>
#include <cmath>

namespace lapar {
namespace {

// Beyond this many rectangles, or this share of the target, one full rectangle is cheaper.
constexpr size_t kMaxRects = 16;
constexpr double kFullShare = 0.6;

int floorEven(double v) { return 2 * static_cast<int>(std::floor(v / 2.0)); }
int ceilEven(double v) { return 2 * static_cast<int>(std::ceil(v / 2.0)); }

}  // namespace

DirtyRegion::DirtyRegion(cv::Size target) : target_(target) {}

void DirtyRegion::reset(cv::Size target) {
  target_ = target;
  rects_.clear();
}

int DirtyRegion::area() const {
  int total = 0;
  for (const cv::Rect& r : rects_) total += r.area();
  return total;
}

void DirtyRegion::addAll() {
  rects_.assign(1, cv::Rect(0, 0, target_.width, target_.height));
}

void DirtyRegion::add(const cv::Rect2f& bounds) {
  if (bounds.width <= 0 || bounds.height <= 0) return;
  // Bounds are in OpenCV pixel coordinates: pixel i covers [i - 0.5, i + 0.5).
  const int x0 = std::max(0, floorEven(bounds.x + 0.5)), y0 = std::max(0, floorEven(bounds.y + 0.5));
  const int x1 = std::min(target_.width, ceilEven(bounds.x + bounds.width + 0.5));
  const int y1 = std::min(target_.height, ceilEven(bounds.y + bounds.height + 0.5));
  if (x1 <= x0 || y1 <= y0) return;
  insertMerged(cv::Rect(x0, y0, x1 - x0, y1 - y0));
  if (rects_.size() > kMaxRects || area() > kFullShare * target_.area()) addAll();
}

void DirtyRegion::insertMerged(cv::Rect rect) {
  // Merge until the new rectangle overlaps none of the others; keeps the set disjoint.
  for (bool merged = true; merged;) {
    merged = false;
    for (auto it = rects_.begin(); it != rects_.end(); ++it) {
      if ((*it & rect).area() > 0) {
        rect |= *it;
        rects_.erase(it);
        merged = true;
        break;
      }
    }
  }
  rects_.push_back(rect);
}

}  // namespace lapar
