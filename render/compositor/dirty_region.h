#pragma once
// DirtyRegion: the part of the overlay layer that holds something, as disjoint rectangles
// aligned to even pixels (so each maps onto whole 2x2 chroma blocks). The compositor clears only
// these next frame and, on the export fast path, blends only these over the video. Thin items
// (outline segments) add thin rectangles, so an outline does not mark its whole interior; many
// small pieces (a sparkline's segments) are coarsened to 32-pixel tiles.

#include <vector>

#include <opencv2/core/types.hpp>

namespace lapar {

class DirtyRegion {
 public:
  explicit DirtyRegion(cv::Size target = {});
  void reset(cv::Size target);
  // Adds the pixels an item may touch (any float rectangle; clipped to the target).
  void add(const cv::Rect2f& bounds);
  // Marks the whole target.
  void addAll();
  // Whether any marked pixel lies in `bounds`.
  bool intersects(const cv::Rect2f& bounds) const;
  void clear() { rects_.clear(); }
  bool empty() const { return rects_.empty(); }
  // Disjoint, even-aligned, inside the target.
  const std::vector<cv::Rect>& rects() const { return rects_; }
  int area() const;

 private:
  cv::Rect alignedPixels(const cv::Rect2f& bounds) const;
  void insertDisjoint(const cv::Rect& rect);
  void coarsen();
  cv::Size target_;
  std::vector<cv::Rect> rects_;
};

// `rect` minus the union of `covered`, as disjoint rectangles.
std::vector<cv::Rect> rectMinus(const cv::Rect& rect, const std::vector<cv::Rect>& covered);

}  // namespace lapar
