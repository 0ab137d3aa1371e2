#include "tracking/tools/tool_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace lapar {

BlobAxis blobAxis(const cv::Mat& labels, int label, const cv::Rect& box) {
  CV_Assert(labels.type() == CV_32SC1);
  // Two passes: moments for the axis, then the extreme projections onto it.
  double n = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  for (int y = box.y; y < box.y + box.height; ++y) {
    const int* row = labels.ptr<int>(y);
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (row[x] != label) continue;
      n += 1;
      sx += x;
      sy += y;
      sxx += static_cast<double>(x) * x;
      syy += static_cast<double>(y) * y;
      sxy += static_cast<double>(x) * y;
    }
  }
  BlobAxis axis;
  axis.area = static_cast<int>(n);
  if (n < 1) return axis;
  axis.centre = {sx / n, sy / n};
  const double cxx = sxx / n - axis.centre.x * axis.centre.x + 1.0 / 12;  // + pixel extent
  const double cyy = syy / n - axis.centre.y * axis.centre.y + 1.0 / 12;
  const double cxy = sxy / n - axis.centre.x * axis.centre.y;
  const double half_trace = (cxx + cyy) / 2;
  const double root = std::sqrt(std::max(0.0, (cxx - cyy) * (cxx - cyy) / 4 + cxy * cxy));
  const double major = half_trace + root, minor = std::max(half_trace - root, 1e-9);
  const double angle = 0.5 * std::atan2(2 * cxy, cxx - cyy);
  axis.dir = {std::cos(angle), std::sin(angle)};
  axis.width = std::sqrt(12 * minor);
  axis.elongation = std::sqrt(major / minor);

  double t_min = std::numeric_limits<double>::max(), t_max = -t_min;
  for (int y = box.y; y < box.y + box.height; ++y) {
    const int* row = labels.ptr<int>(y);
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (row[x] != label) continue;
      const double t = (x - axis.centre.x) * axis.dir[0] + (y - axis.centre.y) * axis.dir[1];
      t_min = std::min(t_min, t);
      t_max = std::max(t_max, t);
    }
  }
  // Pixel centres are sampled: the blob extends half a pixel further at each end.
  t_min -= 0.5;
  t_max += 0.5;
  const cv::Point2d d(axis.dir[0], axis.dir[1]);
  axis.end_a = axis.centre + d * t_min;
  axis.end_b = axis.centre + d * t_max;
  axis.length = t_max - t_min;
  return axis;
}

BorderContact borderContact(const cv::Mat& labels, int label, const cv::Rect& box,
                            const BlobAxis& axis, int margin_px) {
  BorderContact contact;
  const int w = labels.cols, h = labels.rows;
  for (int y = box.y; y < box.y + box.height; ++y) {
    const int* row = labels.ptr<int>(y);
    const bool edge_row = y < margin_px || y >= h - margin_px;
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (row[x] != label) continue;
      if (!edge_row && x >= margin_px && x < w - margin_px) continue;
      ++contact.total;
      const double t = (x - axis.centre.x) * axis.dir[0] + (y - axis.centre.y) * axis.dir[1];
      (t < 0 ? contact.at_a : contact.at_b)++;
    }
  }
  return contact;
}

double distanceToBorder(const cv::Point2d& p, cv::Size size) {
  return std::min({p.x + 0.5, p.y + 0.5, size.width - 0.5 - p.x, size.height - 0.5 - p.y});
}

namespace {

// The dark run from one edge shared by three quarters of the rows (bar on the left or right,
// `rows`) or columns (top or bottom) in the middle 80 % of that side.
int barWidth(const cv::Mat& bgr, int limit, bool rows, bool from_start) {
  const auto dark = [&](int x, int y) {
    const uchar* p = bgr.ptr<uchar>(y) + 3 * x;
    return std::max({p[0], p[1], p[2]}) <= limit;
  };
  const int along = rows ? bgr.rows : bgr.cols, across = rows ? bgr.cols : bgr.rows;
  std::vector<int> runs;
  for (int i = along / 10; i < along - along / 10; ++i) {
    int n = 0;
    while (n < across / 4) {
      const int j = from_start ? n : across - 1 - n;
      if (!(rows ? dark(j, i) : dark(i, j))) break;
      ++n;
    }
    runs.push_back(n);
  }
  if (runs.empty()) return 0;
  std::nth_element(runs.begin(), runs.begin() + runs.size() / 4, runs.end());
  const int w = runs[runs.size() / 4];
  return w >= 2 ? w : 0;
}

}  // namespace

int borderBlackLevel(const cv::Mat& bgr, double fraction) {
  CV_Assert(bgr.type() == CV_8UC3 && !bgr.empty());
  std::vector<uchar> ring;
  const auto add = [&](int x, int y) {
    const uchar* p = bgr.ptr<uchar>(y) + 3 * x;
    ring.push_back(std::max({p[0], p[1], p[2]}));
  };
  for (int x = 0; x < bgr.cols; ++x) add(x, 0), add(x, bgr.rows - 1);
  for (int y = 1; y + 1 < bgr.rows; ++y) add(0, y), add(bgr.cols - 1, y);
  const size_t nth = std::min(ring.size() - 1, static_cast<size_t>(fraction * ring.size()));
  std::nth_element(ring.begin(), ring.begin() + nth, ring.end());
  return ring[nth];
}

cv::Rect pictureInside(const cv::Mat& bgr) {
  const int black = borderBlackLevel(bgr, kOutsideBorderFraction);
  if (black > kOutsideMaxLevel) return {0, 0, bgr.cols, bgr.rows};
  return letterboxBars(bgr, black + kOutsideNoise).inside(bgr.size());
}

void areaDownscale(const cv::Mat& src, cv::Mat& dst, double scale) {
  CV_Assert(scale > 0 && scale <= 1 && !src.empty());
  cv::Mat image = src;
  double left = scale;  // what is left to scale by after the halvings
  // Odd sides would shift the half's pixel grid by a fraction of a pixel.
  while (image.cols % 2 == 0 && image.rows % 2 == 0 && left <= 0.5) {
    cv::Mat half;
    cv::resize(image, half, cv::Size(image.cols / 2, image.rows / 2), 0, 0, cv::INTER_AREA);
    image = half;
    left *= 2;
  }
  // By factors, not to a size: OpenCV maps pixels by the factor it is given.
  if (left < 1)
    cv::resize(image, dst, cv::Size(), left, left, cv::INTER_AREA);
  else if (image.data == src.data)
    src.copyTo(dst);
  else
    dst = image;
}

LetterboxBars letterboxBars(const cv::Mat& bgr, int limit) {
  CV_Assert(bgr.type() == CV_8UC3);
  return {barWidth(bgr, limit, true, true), barWidth(bgr, limit, true, false),
          barWidth(bgr, limit, false, true), barWidth(bgr, limit, false, false)};
}

}  // namespace lapar
