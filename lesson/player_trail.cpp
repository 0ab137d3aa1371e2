#include "lesson/player_trail.h"

#include <cmath>

namespace lapar {
namespace {

constexpr int kFadeSegments = 4;  // the trail's alpha steps down over this many pieces

PolylineItem ring(cv::Point2f centre, float radius, Color color, float width) {
  PolylineItem item;
  for (int i = 0; i < 24; ++i) {
    const double a = 2 * M_PI * i / 24;
    item.points.emplace_back(centre.x + radius * static_cast<float>(std::cos(a)),
                             centre.y + radius * static_cast<float>(std::sin(a)));
  }
  item.closed = true;
  item.color = color;
  item.width_px = width;
  return item;
}

}  // namespace

void PlayerTrails::add(const SceneState& scene) {
  const double t_s = scene.pts_us / 1e6;
  for (const ToolState& tool : scene.tools) {
    auto& points = tools_[tool.id];
    const bool seen = tool.visibility != ToolVisibility::kOutOfView;  // occluded: carried by flow
    points.push_back({t_s, cv::Point2f(static_cast<float>(tool.tip_px.x),
                                       static_cast<float>(tool.tip_px.y)), seen});
    while (!points.empty() && points.front().t_s < t_s - keep_s_) points.pop_front();
  }
}

void PlayerTrails::append(const TipTrailOverlay& overlay, double now_s, float opacity,
                          float scale, DrawList& out) const {
  const auto it = tools_.find(overlay.tool);
  if (it == tools_.end() || it->second.empty()) return;
  const double from_s = now_s - overlay.length_s;
  const float width = static_cast<float>(overlay.width_px) * scale;
  // One polyline per (seen run x fade segment); older pieces are fainter.
  PolylineItem piece;
  int piece_segment = -1;
  auto flush = [&] {
    if (piece.points.size() >= 2) out.items.push_back(piece);
    piece.points.clear();
  };
  for (const Point& p : it->second) {
    if (p.t_s < from_s || p.t_s > now_s) continue;
    if (!p.seen) {
      flush();
      continue;
    }
    const int segment = std::min(kFadeSegments - 1, static_cast<int>((p.t_s - from_s) /
                                                        overlay.length_s * kFadeSegments));
    if (segment != piece_segment && !piece.points.empty()) {
      const cv::Point2f joint = piece.points.back();
      flush();
      piece.points.push_back(joint);  // pieces meet without a gap
    }
    piece_segment = segment;
    piece.color = overlay.color;
    piece.color.a *= opacity * (segment + 1) / static_cast<float>(kFadeSegments);
    piece.width_px = width;
    piece.points.push_back(p.p);
  }
  flush();
  const Point& last = it->second.back();
  if (last.seen && last.t_s <= now_s && last.t_s >= from_s) {
    Color c = overlay.color;
    c.a *= opacity;
    out.items.push_back(ring(last.p, 3.0f * width, c, std::max(1.5f, width * 0.6f)));
  }
}

}  // namespace lapar
