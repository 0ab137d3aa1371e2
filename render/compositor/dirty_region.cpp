#include "render/compositor/dirty_region.h"

#include <algorithm>
#include <cmath>

namespace lapar {
namespace {

// Beyond this many rectangles they are replaced by the kTile-pixel tiles they touch (far-apart
// items stay apart: a bounding box of a HUD's corners would be most of the frame); beyond this
// share of the target, the whole target.
constexpr size_t kMaxRects = 64;
constexpr int kTile = 32;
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
  const cv::Rect rect = alignedPixels(bounds);
  if (rect.empty()) return;
  insertDisjoint(rect);
  if (rects_.size() > kMaxRects) coarsen();
  if (rects_.size() > kMaxRects) {
    // Tiles in a pattern too scattered to merge: the bounding box is cheaper to draw.
    cv::Rect all = rects_.front();
    for (const cv::Rect& r : rects_) all |= r;
    rects_.assign(1, all);
  }
  if (area() > kFullShare * target_.area()) addAll();
}

// Each rectangle becomes the tiles it touches; each tile row's runs of marked tiles become
// rectangles, and a run spanning the same columns as one ending on the row above extends it.
void DirtyRegion::coarsen() {
  const int cols = (target_.width + kTile - 1) / kTile;
  const int rows = (target_.height + kTile - 1) / kTile;
  std::vector<uint8_t> marked(static_cast<size_t>(cols) * rows, 0);
  for (const cv::Rect& r : rects_)
    for (int ty = r.y / kTile; ty <= (r.br().y - 1) / kTile; ++ty)
      for (int tx = r.x / kTile; tx <= (r.br().x - 1) / kTile; ++tx) marked[ty * cols + tx] = 1;
  std::vector<cv::Rect> blocks;  // in tiles
  for (int ty = 0; ty < rows; ++ty) {
    for (int tx = 0; tx < cols;) {
      if (!marked[ty * cols + tx]) {
        ++tx;
        continue;
      }
      const int x0 = tx;
      while (tx < cols && marked[ty * cols + tx]) ++tx;
      auto above = std::find_if(blocks.begin(), blocks.end(), [&](const cv::Rect& b) {
        return b.x == x0 && b.width == tx - x0 && b.br().y == ty;
      });
      if (above != blocks.end())
        ++above->height;
      else
        blocks.emplace_back(x0, ty, tx - x0, 1);
    }
  }
  const cv::Rect target(0, 0, target_.width, target_.height);
  rects_.clear();
  for (const cv::Rect& b : blocks)
    rects_.push_back(cv::Rect(b.x * kTile, b.y * kTile, b.width * kTile, b.height * kTile) &
                     target);
}

bool DirtyRegion::intersects(const cv::Rect2f& bounds) const {
  const cv::Rect rect = alignedPixels(bounds);
  for (const cv::Rect& r : rects_)
    if ((r & rect).area() > 0) return true;
  return false;
}

cv::Rect DirtyRegion::alignedPixels(const cv::Rect2f& bounds) const {
  if (!(bounds.width > 0 && bounds.height > 0)) return {};
  // Bounds are in OpenCV pixel coordinates: pixel i covers [i - 0.5, i + 0.5).
  const int x0 = std::max(0, floorEven(bounds.x + 0.5)), y0 = std::max(0, floorEven(bounds.y + 0.5));
  const int x1 = std::min(target_.width, ceilEven(bounds.x + bounds.width + 0.5));
  const int y1 = std::min(target_.height, ceilEven(bounds.y + bounds.height + 0.5));
  if (x1 <= x0 || y1 <= y0) return {};
  return {x0, y0, x1 - x0, y1 - y0};
}

void DirtyRegion::insertDisjoint(const cv::Rect& rect) {
  // Keep the set disjoint without growing it: add only the parts not covered yet.
  const std::vector<cv::Rect> pieces = rectMinus(rect, rects_);
  rects_.insert(rects_.end(), pieces.begin(), pieces.end());
}

std::vector<cv::Rect> rectMinus(const cv::Rect& rect, const std::vector<cv::Rect>& covered) {
  // A rectangle minus another is at most four rectangles, all even-aligned if both are.
  std::vector<cv::Rect> pieces;
  if (!rect.empty()) pieces.push_back(rect);
  for (const cv::Rect& existing : covered) {
    std::vector<cv::Rect> next;
    for (const cv::Rect& p : pieces) {
      const cv::Rect overlap = p & existing;
      if (overlap.area() <= 0) {
        next.push_back(p);
        continue;
      }
      if (overlap.y > p.y) next.emplace_back(p.x, p.y, p.width, overlap.y - p.y);
      if (overlap.br().y < p.br().y)
        next.emplace_back(p.x, overlap.br().y, p.width, p.br().y - overlap.br().y);
      if (overlap.x > p.x) next.emplace_back(p.x, overlap.y, overlap.x - p.x, overlap.height);
      if (overlap.br().x < p.br().x)
        next.emplace_back(overlap.br().x, overlap.y, p.br().x - overlap.br().x, overlap.height);
    }
    pieces.swap(next);
    if (pieces.empty()) break;
  }
  return pieces;
}

}  // namespace lapar
