#pragma once
// Polyline tessellation for the anti-aliased line shader: one triangle strip with miter joins
// (limited to 4x the half width), one pixel of margin for the soft edge, and per-vertex
// distances across and along the line. CPU only, tested without GL.
// Does NOT handle self-overlap at very sharp turns (the inner side may fold).

#include <vector>

#include <opencv2/core/types.hpp>

namespace lapar {

struct PolylineVertex {
  float x, y;    // target pixels (OpenCV convention)
  float across;  // signed distance from the centre line, pixels
  float along;   // arc length from the first point, pixels
};

struct PolylineMesh {
  std::vector<PolylineVertex> strip;
  float length = 0.0f;      // total arc length
  float half_width = 0.5f;  // geometric half width (at least 0.5)
  float alpha_scale = 1.0f; // < 1 for lines thinner than a pixel
  bool closed = false;
};

// Consecutive duplicate points are dropped; fewer than two distinct points give an empty mesh.
PolylineMesh tessellatePolyline(const std::vector<cv::Point2f>& points, bool closed,
                                float width_px);

}  // namespace lapar
