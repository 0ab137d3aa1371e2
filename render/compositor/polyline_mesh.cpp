#include "render/compositor/polyline_mesh.h"

#include <algorithm>
#include <cmath>

namespace lapar {
namespace {

constexpr float kMiterLimit = 4.0f;
constexpr float kEdgeMargin = 1.0f;  // pixels of soft edge beyond the half width

cv::Point2f normalOf(cv::Point2f d) { return {-d.y, d.x}; }
cv::Point2f unit(cv::Point2f v) { return v * (1.0f / std::hypot(v.x, v.y)); }

std::vector<cv::Point2f> distinctPoints(const std::vector<cv::Point2f>& points, bool closed) {
  std::vector<cv::Point2f> out;
  for (const cv::Point2f& p : points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    if (out.empty() || cv::norm(p - out.back()) > 1e-4) out.push_back(p);
  }
  if (closed && out.size() > 2 && cv::norm(out.front() - out.back()) <= 1e-4) out.pop_back();
  return out;
}

}  // namespace

PolylineMesh tessellatePolyline(const std::vector<cv::Point2f>& points, bool closed,
                                float width_px) {
  PolylineMesh mesh;
  std::vector<cv::Point2f> p = distinctPoints(points, closed);
  mesh.closed = closed && p.size() > 2;
  if (p.size() < 2 || !(width_px > 0)) return mesh;
  mesh.half_width = std::max(0.5f, width_px / 2);
  mesh.alpha_scale = std::min(1.0f, width_px);
  if (mesh.closed) p.push_back(p.front());
  const size_t n = p.size();
  std::vector<cv::Point2f> dir(n - 1);
  for (size_t i = 0; i + 1 < n; ++i) dir[i] = unit(p[i + 1] - p[i]);

  const float reach = mesh.half_width + kEdgeMargin;
  float along = 0.0f;
  for (size_t i = 0; i < n; ++i) {
    if (i > 0) along += static_cast<float>(cv::norm(p[i] - p[i - 1]));
    cv::Point2f offset;
    cv::Point2f position = p[i];
    float vertex_along = along;
    const bool first = i == 0, last = i + 1 == n;
    if (!mesh.closed && (first || last)) {
      // Butt end, pushed out by the soft-edge margin.
      const cv::Point2f d = first ? dir.front() : dir.back();
      offset = normalOf(d) * reach;
      position += d * (first ? -kEdgeMargin : kEdgeMargin);
      vertex_along += first ? -kEdgeMargin : kEdgeMargin;
    } else {
      const cv::Point2f d_in = first || last ? dir.back() : dir[i - 1];
      const cv::Point2f d_out = first || last ? dir.front() : dir[i];
      const cv::Point2f n_in = normalOf(d_in), n_out = normalOf(d_out);
      cv::Point2f miter = n_in + n_out;
      const float miter_len = std::hypot(miter.x, miter.y);
      if (miter_len < 1e-3f) {
        offset = n_out * reach;  // a U-turn: no sensible miter
      } else {
        miter *= 1.0f / miter_len;
        const float scale = std::min(kMiterLimit, 1.0f / std::max(1e-3f, miter.dot(n_out)));
        offset = miter * (reach * scale);
      }
    }
    mesh.strip.push_back({position.x + offset.x, position.y + offset.y, reach, vertex_along});
    mesh.strip.push_back({position.x - offset.x, position.y - offset.y, -reach, vertex_along});
  }
  mesh.length = along;
  return mesh;
}

}  // namespace lapar
