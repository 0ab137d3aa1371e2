#pragma once
// Shape measurements shared by the tip detectors: the principal axis of a segmented blob (a
// marker band, a shaft) with its two ends, length and width, and which end of it lies where
// the image border cuts the instrument.
//
// It does NOT segment anything: callers pass a label image from connected components.

#include <algorithm>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

namespace lapar {

// The upper median (0 for none).
inline double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// A point found in an image scaled by `scale`, in the full image's pixels (pixel centres align).
inline cv::Point2d toFull(const cv::Point2d& p, double scale) {
  return (p + cv::Point2d(0.5, 0.5)) * (1.0 / scale) - cv::Point2d(0.5, 0.5);
}

struct BlobAxis {
  cv::Point2d centre;     // centroid
  cv::Vec2d dir{1, 0};    // unit principal axis, from end_a towards end_b
  cv::Point2d end_a, end_b;  // on the axis, at the blob's extreme projections
  double length = 0;      // end_a to end_b
  double width = 0;       // across the axis: sqrt(12 * minor variance) (exact for a bar)
  double elongation = 1;  // sqrt(major / minor variance)
  int area = 0;
};

// The principal axis of the pixels of `labels` (CV_32S) equal to `label` inside `box`.
BlobAxis blobAxis(const cv::Mat& labels, int label, const cv::Rect& box);

// How many of the blob's pixels lie within margin_px of the image border, near end_a and
// near end_b (a shaft enters the view through the border at its proximal end).
struct BorderContact {
  int at_a = 0, at_b = 0;
  int total = 0;
};
BorderContact borderContact(const cv::Mat& labels, int label, const cv::Rect& box,
                            const BlobAxis& axis, int margin_px);

// Distance from p to the nearest image border (negative outside the image).
double distanceToBorder(const cv::Point2d& p, cv::Size size);

// Letterbox or pillarbox bars (BGR frame): on each side, the run of pixels from the edge no
// brighter than `limit` (in each channel) that three quarters of that side's rows or columns
// share, up to a quarter of the frame; a shaft or a shadow reaching the edge lengthens the
// runs of a minority only. Runs under 2 px are not bars.
struct LetterboxBars {
  int left = 0, right = 0, top = 0, bottom = 0;
  // The frame inside the bars: what holds picture.
  cv::Rect inside(cv::Size size) const {
    return {left, top, size.width - left - right, size.height - top - bottom};
  }
};
LetterboxBars letterboxBars(const cv::Mat& bgr, int limit);

// The level (max of B, G, R) that `fraction` of the frame's border pixels are no brighter
// than: where that is dark, the black of the outside of the picture (letterbox, endoscope ring).
int borderBlackLevel(const cv::Mat& bgr, double fraction);

// What counts as the black outside of the picture: the darkest kOutsideBorderFraction of the
// border, if no brighter than kOutsideMaxLevel, up to kOutsideNoise above it (compression).
constexpr double kOutsideBorderFraction = 0.05;
constexpr int kOutsideMaxLevel = 45, kOutsideNoise = 10;

// The frame inside its letterbox bars (the whole frame when its border is not that black).
cv::Rect pictureInside(const cv::Mat& bgr);

// What cv::resize(src, dst, {}, scale, scale, cv::INTER_AREA) gives (scale <= 1), by halvings
// while a half is still no smaller than the result, then one resize for the rest: OpenCV
// halves several times faster than it resizes by any other ratio (720p to 320 px wide: 0.5 ms
// instead of 1.5 on one core). Each halving rounds: levels may differ from it by one or two.
void areaDownscale(const cv::Mat& src, cv::Mat& dst, double scale);

}  // namespace lapar
