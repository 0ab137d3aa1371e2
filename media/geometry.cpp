#include "media/geometry.h"

#include <cmath>
#include <opencv2/core.hpp>

namespace lapar {

cv::Point2d applyHomography(const cv::Matx33d& h, const cv::Point2d& p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1.0);
  return {q[0] / q[2], q[1] / q[2]};
}

cv::Matx33d homographyFromQuads(const std::array<cv::Point2d, 4>& src,
                                const std::array<cv::Point2d, 4>& dst) {
  // Direct linear solve with h22 = 1: eight equations, eight unknowns.
  cv::Matx<double, 8, 8> a;
  cv::Matx<double, 8, 1> b;
  for (int i = 0; i < 4; ++i) {
    const double x = src[i].x, y = src[i].y, u = dst[i].x, v = dst[i].y;
    const double row0[8] = {x, y, 1, 0, 0, 0, -u * x, -u * y};
    const double row1[8] = {0, 0, 0, x, y, 1, -v * x, -v * y};
    for (int j = 0; j < 8; ++j) {
      a(2 * i, j) = row0[j];
      a(2 * i + 1, j) = row1[j];
    }
    b(2 * i) = u;
    b(2 * i + 1) = v;
  }
  cv::Matx<double, 8, 1> h;
  cv::solve(a, b, h, cv::DECOMP_LU);
  return {h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), 1.0};
}

cv::Matx33d normalizeHomography(const cv::Matx33d& h) {
  if (std::abs(h(2, 2)) < 1e-12) return h;
  return h * (1.0 / h(2, 2));
}

}  // namespace lapar
