#include "lesson/draw/anchor_debug_layer.h"

#include <cstdio>

namespace lapar {
namespace {

constexpr Color kInlier{0.2f, 0.95f, 0.35f, 0.95f};
constexpr Color kOutlier{1.0f, 0.55f, 0.1f, 0.95f};

PolylineItem square(const cv::Point2f& c, float half, const Color& color, float width) {
  PolylineItem item;
  item.points = {c + cv::Point2f(-half, -half), c + cv::Point2f(half, -half),
                 c + cv::Point2f(half, half), c + cv::Point2f(-half, half)};
  item.closed = true;
  item.color = color;
  item.width_px = width;
  return item;
}

}  // namespace

Color anchorStatusColor(AnchorStatus status) {
  switch (status) {
    case AnchorStatus::kTracking: return {0.2f, 0.95f, 0.35f, 1.0f};
    case AnchorStatus::kReacquired: return {0.2f, 0.85f, 1.0f, 1.0f};
    case AnchorStatus::kLost: return {1.0f, 0.25f, 0.2f, 1.0f};
    case AnchorStatus::kAcquiring: return {1.0f, 0.85f, 0.2f, 1.0f};
  }
  return {};
}

std::vector<DrawItem> anchorDebugItems(const AnchorDebug& debug, const AnchorState& state,
                                       float scale, int slot) {
  std::vector<DrawItem> items;
  const Color colour = anchorStatusColor(state.status);
  if (debug.region.size() >= 2) {
    PolylineItem outline;
    outline.points = debug.region;
    outline.closed = true;
    outline.color = colour;
    outline.width_px = 2.0f * scale;
    items.emplace_back(std::move(outline));
  }
  for (size_t i = 0; i < debug.features.size(); ++i) {
    const bool inlier = i < debug.inlier.size() && debug.inlier[i];
    items.emplace_back(square(debug.features[i], 2.5f * scale, inlier ? kInlier : kOutlier,
                              1.2f * scale));
  }
  TextItem label;
  char text[128];
  std::snprintf(text, sizeof(text), "%s %s %.2f", state.id.c_str(),
                toString(state.status).c_str(), state.confidence);
  label.utf8 = text;
  label.size_px = 14.0f * scale;
  label.color = colour;
  label.background = {0, 0, 0, 0.55f};
  label.padding_px = 3.0f * scale;
  cv::Point2f anchor_at(8 * scale, 8 * scale + slot * label.size_px * 2.0f);
  if (!debug.region.empty()) {
    anchor_at = debug.region.front();
    for (const auto& p : debug.region)
      if (p.y < anchor_at.y) anchor_at = p;  // above the region's top
    anchor_at.y -= label.size_px * 1.6f;
  }
  label.position = anchor_at;
  items.emplace_back(std::move(label));
  return items;
}

}  // namespace lapar
