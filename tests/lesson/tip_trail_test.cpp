// Tip markers and fading trails as DrawList items, without GL: what is drawn, where, how
// transparent, and where the trail breaks.
#include <gtest/gtest.h>

#include <cmath>

#include "lesson/draw/tip_trail.h"

namespace lapar {
namespace {

const cv::Size k720p(1280, 720);
constexpr double kFps = 30;

ToolState tool(const std::string& id, cv::Point2d tip, ToolVisibility v) {
  ToolState s;
  s.id = id;
  s.tip_px = tip;
  s.visibility = v;
  return s;
}

int64_t pts(int i) { return static_cast<int64_t>(std::llround(i * 1e6 / kFps)); }

std::vector<const PolylineItem*> polylines(const DrawList& list) {
  std::vector<const PolylineItem*> out;
  for (const auto& item : list.items)
    if (const auto* p = std::get_if<PolylineItem>(&item)) out.push_back(p);
  return out;
}

TEST(TipTrail, FadesTheLastSecondsAndRingsTheTip) {
  TipTrail trail;  // 2 s
  const int frames = 90;  // 3 s, 10 px per frame to the right
  for (int i = 0; i < frames; ++i)
    trail.add(pts(i), {tool("left", {100.0 + 10 * i, 300}, ToolVisibility::kVisible)});
  DrawList list;
  trail.append(pts(frames - 1), k720p, list);
  const auto lines = polylines(list);
  ASSERT_EQ(lines.size(), 8u + 2u);  // fade_steps pieces, then halo and ring
  float previous_alpha = 0;
  for (size_t i = 0; i < 8; ++i) {
    EXPECT_FALSE(lines[i]->closed);
    EXPECT_GT(lines[i]->color.a, previous_alpha) << "piece " << i;  // newer is more opaque
    previous_alpha = lines[i]->color.a;
    if (i > 0) {
      EXPECT_EQ(lines[i]->points.front(), lines[i - 1]->points.back());  // no gaps
    }
    EXPECT_FLOAT_EQ(lines[i]->width_px, 4.0f * 720 / 1080);
  }
  // Only the last 2 s: 60 frames back from the tip, 10 px each.
  const float tip_x = 100.0f + 10 * (frames - 1);
  EXPECT_GE(lines[0]->points.front().x, tip_x - 10 * 60 - 1e-3);
  EXPECT_EQ(lines[7]->points.back(), cv::Point2f(tip_x, 300));
  // The ring: around the tip, the colour of the left hand, solid.
  const PolylineItem& ring = *lines.back();
  EXPECT_TRUE(ring.closed);
  EXPECT_EQ(ring.dash_px, 0);
  for (const auto& p : ring.points)
    EXPECT_NEAR(cv::norm(p - cv::Point2f(tip_x, 300)), 14.0 * 720 / 1080, 1e-3);
  EXPECT_FLOAT_EQ(ring.color.b, 1.0f);
  EXPECT_FLOAT_EQ(ring.color.a, 1.0f);
}

TEST(TipTrail, BreaksWhereTheTipWasNotSeen) {
  TipTrail trail;
  for (int i = 0; i < 40; ++i) {
    const bool gone = i >= 15 && i < 25;
    trail.add(pts(i), {tool("right", {400.0 + 5 * i, 200.0 + (i >= 25 ? 100 : 0)},
                            gone ? ToolVisibility::kOutOfView : ToolVisibility::kVisible)});
  }
  DrawList list;
  trail.append(pts(39), k720p, list);
  for (const PolylineItem* p : polylines(list)) {
    if (p->closed) continue;
    for (size_t k = 1; k < p->points.size(); ++k)
      EXPECT_LT(cv::norm(p->points[k] - p->points[k - 1]), 6.0) << "a segment spans the gap";
  }
}

TEST(TipTrail, OccludedIsDashedAndFainterOutOfViewHasNoMarker) {
  TipTrail trail;
  trail.add(pts(0), {tool("left", {100, 100}, ToolVisibility::kVisible),
                     tool("right", {500, 100}, ToolVisibility::kVisible)});
  trail.add(pts(1), {tool("left", {102, 100}, ToolVisibility::kOccluded),
                     tool("right", {0, 0}, ToolVisibility::kOutOfView)});
  DrawList list;
  trail.append(pts(1), k720p, list);
  int rings = 0;
  for (const PolylineItem* p : polylines(list)) {
    if (!p->closed) continue;
    ++rings;
    EXPECT_NEAR(p->points[0].x, 102 + 14.0 * 720 / 1080, 1e-3);  // only the left tool's
    EXPECT_GT(p->dash_px, 0);
    EXPECT_LT(p->color.a, 0.6f);
  }
  EXPECT_EQ(rings, 2);  // halo and ring
}

TEST(TipTrail, DropsSamplesOlderThanTheTrail) {
  TipTrailStyle style;
  style.trail_s = 0.5;
  TipTrail trail(style);
  for (int i = 0; i < 60; ++i)
    trail.add(pts(i), {tool("third", {10.0 * i, 50}, ToolVisibility::kVisible)});
  DrawList list;
  trail.append(pts(59), k720p, list);
  for (const PolylineItem* p : polylines(list)) {
    if (p->closed) continue;
    for (const auto& q : p->points) {
      EXPECT_GE(q.x, 10 * (59 - 15) - 1e-3);
    }
  }
  EXPECT_FLOAT_EQ(polylines(list).back()->color.r, style.other.r);  // no colour of its own
}

}  // namespace
}  // namespace lapar
