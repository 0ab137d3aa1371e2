#include "render/compositor/overlay_blend.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "media/error.h"

namespace lapar {
namespace {

// One plane's conversion row in 16.16 fixed point, applied to 8-bit premultiplied values:
// (m * (rgb, a) / 255) * 255, the offset column multiplying alpha (premultiplied).
struct PlaneRow {
  int32_t r, g, b, a;
};

PlaneRow rowOf(const cv::Matx44f& m, int row) {
  const auto fixed = [](float v) { return static_cast<int32_t>(std::lround(v * 65536.0f)); };
  return {fixed(m(row, 0)), fixed(m(row, 1)), fixed(m(row, 2)), fixed(m(row, 3))};
}

// under * (255 - a) / 255 + over, rounded, with the video's weight (255 - a) / 255 in 16.16
// fixed point: 65536 / 255 = 257.004, so (255 - a) * 257 (off by under 0.004 of a level).
// Clear pixels come out unchanged.
inline uint8_t blended(int32_t under, int32_t over_fixed, int32_t weight_fixed) {
  const int32_t v = (under * weight_fixed + over_fixed + 32768) >> 16;
  return static_cast<uint8_t>(std::clamp(v, 0, 255));
}

void blendLuma(const cv::Mat& rgba, cv::Point at, const PlaneRow& k, cv::Mat& y_plane) {
  const int n = rgba.cols;
  for (int y = 0; y < rgba.rows; ++y) {
    const uint8_t* __restrict o = rgba.ptr<uint8_t>(y);
    uint8_t* __restrict d = y_plane.ptr<uint8_t>(at.y + y) + at.x;
    // Branch-free so that it vectorises (most of a dirty rectangle is clear).
    for (int x = 0; x < n; ++x) {
      const int32_t r = o[4 * x], g = o[4 * x + 1], b = o[4 * x + 2], a = o[4 * x + 3];
      d[x] = blended(d[x], k.r * r + k.g * g + k.b * b + k.a * a, (255 - a) * 257);
    }
  }
}

void blendChroma(const cv::Mat& rgba, cv::Point at, const PlaneRow& ku, const PlaneRow& kv,
                 cv::Mat& u_plane, cv::Mat& v_plane) {
  const int n = rgba.cols / 2;
  for (int y = 0; y + 1 < rgba.rows; y += 2) {
    const uint8_t* __restrict t = rgba.ptr<uint8_t>(y);
    const uint8_t* __restrict b = rgba.ptr<uint8_t>(y + 1);
    uint8_t* __restrict u = u_plane.ptr<uint8_t>((at.y + y) / 2) + at.x / 2;
    uint8_t* __restrict v = v_plane.ptr<uint8_t>((at.y + y) / 2) + at.x / 2;
    for (int x = 0; x < n; ++x) {
      // Sums of the 2x2 block: the mean is a quarter, folded into the rounding shift.
      const int i = 8 * x;
      const int32_t r = t[i] + t[i + 4] + b[i] + b[i + 4];
      const int32_t g = t[i + 1] + t[i + 5] + b[i + 1] + b[i + 5];
      const int32_t bl = t[i + 2] + t[i + 6] + b[i + 2] + b[i + 6];
      const int32_t a4 = t[i + 3] + t[i + 7] + b[i + 3] + b[i + 7];
      const int32_t weight = ((4 * 255 - a4) * 257) >> 2;
      u[x] = blended(u[x], (ku.r * r + ku.g * g + ku.b * bl + ku.a * a4) >> 2, weight);
      v[x] = blended(v[x], (kv.r * r + kv.g * g + kv.b * bl + kv.a * a4) >> 2, weight);
    }
  }
}

}  // namespace

void blendOverlayIntoI420(const cv::Mat& rgba, cv::Point at, const cv::Matx44f& rgb_to_yuv,
                          YuvPlanes& planes) {
  if (rgba.empty()) return;
  if (rgba.type() != CV_8UC4) throw Error("blendOverlayIntoI420: the overlay is not RGBA8");
  const cv::Rect where(at, rgba.size());
  if ((where.x | where.y | where.width | where.height) & 1 ||
      (where & cv::Rect(0, 0, planes.y.cols, planes.y.rows)) != where)
    throw Error("blendOverlayIntoI420: patch " + std::to_string(where.width) + "x" +
                std::to_string(where.height) + " at " + std::to_string(where.x) + "," +
                std::to_string(where.y) + " is not even-aligned inside the planes");
  blendLuma(rgba, at, rowOf(rgb_to_yuv, 0), planes.y);
  blendChroma(rgba, at, rowOf(rgb_to_yuv, 1), rowOf(rgb_to_yuv, 2), planes.u, planes.v);
}

}  // namespace lapar
