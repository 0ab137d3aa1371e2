#include "lesson/draw/tip_trail.h"

#include <algorithm>
#include <cmath>

namespace lapar {
namespace {

constexpr int kRingSegments = 24;
constexpr float kOccludedAlpha = 0.55f;

PolylineItem ring(const cv::Point2f& c, float radius, float width, Color color) {
  PolylineItem p;
  for (int i = 0; i < kRingSegments; ++i) {
    const double a = 2 * 3.14159265358979323846 * i / kRingSegments;
    p.points.emplace_back(c.x + radius * static_cast<float>(std::cos(a)),
                          c.y + radius * static_cast<float>(std::sin(a)));
  }
  p.closed = true;
  p.color = color;
  p.width_px = width;
  return p;
}

}  // namespace

TipTrail::TipTrail(TipTrailStyle style) : style_(std::move(style)) {}

void TipTrail::add(int64_t pts_us, const std::vector<ToolState>& tools) {
  const int64_t keep_us = static_cast<int64_t>(style_.trail_s * 1e6);
  for (const ToolState& t : tools) {
    if (!tools_.count(t.id)) order_.push_back(t.id);
    Tool& tool = tools_[t.id];
    tool.last = t.visibility;
    const bool seen = t.visibility != ToolVisibility::kOutOfView;
    tool.samples.push_back({pts_us, cv::Point2f(t.tip_px), seen});
  }
  for (auto& [id, tool] : tools_)
    while (!tool.samples.empty() && tool.samples.front().pts_us < pts_us - keep_us)
      tool.samples.pop_front();
}

Color TipTrail::colorOf(const std::string& id) const {
  const auto it = style_.colors.find(id);
  return it == style_.colors.end() ? style_.other : it->second;
}

// Runs of seen samples, cut into fade_steps pieces by age; each piece's opacity falls linearly
// from the newest (full) to the trail's end (zero). Neighbouring pieces share a vertex.
void TipTrail::appendTrail(const std::string& id, const Tool& tool, int64_t now_us, float scale,
                           DrawList& out) const {
  const double trail_us = style_.trail_s * 1e6;
  const double step_us = trail_us / std::max(1, style_.fade_steps);
  PolylineItem piece;
  int piece_step = -1;
  auto flush = [&] {
    if (piece.points.size() >= 2) out.items.push_back(piece);
    piece.points.clear();
  };
  for (const Sample& s : tool.samples) {
    if (!s.seen) {
      flush();
      piece_step = -1;
      continue;
    }
    const int step = static_cast<int>((now_us - s.pts_us) / step_us);
    if (step != piece_step) {
      const cv::Point2f last = piece.points.empty() ? s.tip_px : piece.points.back();
      const bool join = !piece.points.empty();
      flush();
      if (join) piece.points.push_back(last);
      piece_step = step;
      Color c = colorOf(id);
      const double age = std::clamp((step + 0.5) * step_us / trail_us, 0.0, 1.0);
      c.a *= style_.opacity * static_cast<float>(1.0 - age);
      piece.color = c;
      piece.width_px = style_.line_width_px * scale;
    }
    piece.points.push_back(s.tip_px);
  }
  flush();
}

void TipTrail::appendMarker(const std::string& id, const Tool& tool, float scale,
                            DrawList& out) const {
  if (tool.last == ToolVisibility::kOutOfView || tool.samples.empty()) return;
  Color c = colorOf(id);
  c.a *= style_.opacity;
  const bool occluded = tool.last == ToolVisibility::kOccluded;
  if (occluded) c.a *= kOccludedAlpha;
  const float r = style_.ring_radius_px * scale, w = style_.line_width_px * scale;
  PolylineItem halo = ring(tool.samples.back().tip_px, r, w + 2 * scale, {0, 0, 0, 0.45f * c.a});
  PolylineItem marker = ring(tool.samples.back().tip_px, r, w, c);
  if (occluded) {
    marker.dash_px = halo.dash_px = r * 0.6f;
    marker.gap_px = halo.gap_px = r * 0.45f;
  }
  out.items.push_back(std::move(halo));
  out.items.push_back(std::move(marker));
}

void TipTrail::append(int64_t now_us, cv::Size frame, DrawList& out) const {
  const float scale = static_cast<float>(frame.height) / 1080.0f;
  for (const std::string& id : order_) appendTrail(id, tools_.at(id), now_us, scale, out);
  for (const std::string& id : order_) appendMarker(id, tools_.at(id), scale, out);
}

}  // namespace lapar
