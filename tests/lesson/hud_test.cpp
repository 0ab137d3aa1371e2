// The HUD layout without GL: what it draws, where, in which colours, at 720p and 1080p.
#include <gtest/gtest.h>

#include "lesson/draw/hud.h"

namespace lapar {
namespace {

LiveMetrics sample(bool left_visible) {
  MotionAnalyzer analyzer(LengthUnit::kMillimetre, true, MotionSettings{});
  for (int i = 0; i <= 300; ++i) {
    const double t = i / 60.0;
    analyzer.add("right", {t, {30 * std::cos(t), 30 * std::sin(t), 80}, true});
    analyzer.add("left", {t, {10 * t, 0, 80}, left_visible || t < 3});
  }
  return analyzer.live();
}

std::vector<const TextItem*> texts(const DrawList& list) {
  std::vector<const TextItem*> out;
  for (const DrawItem& item : list.items)
    if (const auto* t = std::get_if<TextItem>(&item)) out.push_back(t);
  return out;
}

const TextItem* findText(const DrawList& list, const std::string& prefix) {
  for (const TextItem* t : texts(list))
    if (t->utf8.rfind(prefix, 0) == 0) return t;
  return nullptr;
}

TEST(Hud, DrawsEveryWidgetInsideTheFrame) {
  for (const cv::Size size : {cv::Size(1280, 720), cv::Size(1920, 1080)}) {
    DrawList list;
    appendHud(sample(true), LengthUnit::kMillimetre, nullptr, HudConfig{}, size, list);
    int rects = 0, lines = 0;
    for (const DrawItem& item : list.items) {
      rects += std::holds_alternative<RectItem>(item);
      lines += std::holds_alternative<PolylineItem>(item);
      const cv::Rect2f b = itemBounds(item);
      if (b.area() > 0) {
        EXPECT_GE(b.x, 0);
        EXPECT_LE(b.br().x, size.width);
        EXPECT_LE(b.br().y, size.height);
      }
    }
    EXPECT_EQ(rects, 1 + 2 * 2);  // clock, and per tool a panel and a sparkline box
    EXPECT_GE(lines, 4);          // per tool the idle line and the speed line
    ASSERT_NE(findText(list, "00:05"), nullptr);
    EXPECT_NE(findText(list, "Path"), nullptr);
    EXPECT_NE(findText(list, "Smoothness"), nullptr);
    EXPECT_EQ(findText(list, "\xE2\x9A\xA0"), nullptr);  // no warning: both seen
    // Legible: the smallest text is at least 12 px at 720p.
    for (const TextItem* t : texts(list)) EXPECT_GE(t->size_px, 12.0f * size.height / 720);
  }
}

TEST(Hud, WarnsWhenAToolIsOutOfView) {
  DrawList list;
  appendHud(sample(false), LengthUnit::kMillimetre, nullptr, HudConfig{}, {1920, 1080}, list);
  const TextItem* warning = findText(list, "\xE2\x9A\xA0");
  ASSERT_NE(warning, nullptr);
  EXPECT_NE(warning->utf8.find("Left instrument out of view (2 s)"), std::string::npos);
  EXPECT_EQ(warning->align, TextAlign::kCenter);
  EXPECT_NEAR(warning->position.x, 960, 1);
  // Its speed is not shown as a speed it does not have now.
  int speeds = 0;
  for (const TextItem* t : texts(list)) speeds += t->utf8.size() > 5 && t->utf8.ends_with(" mm/s");
  EXPECT_EQ(speeds, 1);  // the right instrument's
  DrawList both;
  appendHud(sample(true), LengthUnit::kMillimetre, nullptr, HudConfig{}, {1920, 1080}, both);
  speeds = 0;
  for (const TextItem* t : texts(both)) speeds += t->utf8.size() > 5 && t->utf8.ends_with(" mm/s");
  EXPECT_EQ(speeds, 2);
}

TEST(Hud, ColoursValuesAgainstBands) {
  const ReferenceBands bands = parseReferenceBands(
      R"({"metrics": {"path_length": {"good": [0, 1]}, "idle_time_pct": {"good": [0, 50]}}})", "b");
  HudConfig config;
  config.tools = {"right"};
  DrawList list;
  appendHud(sample(true), LengthUnit::kMillimetre, &bands, config, {1280, 720}, list);
  const auto color = [&](const std::string& suffix) {
    for (const TextItem* t : texts(list))
      if (t->utf8.size() >= suffix.size() &&
          t->utf8.compare(t->utf8.size() - suffix.size(), suffix.size(), suffix) == 0)
        return t->color;
    ADD_FAILURE() << suffix;
    return Color{};
  };
  const Color outside = hudColor(BandStatus::kOutside), good = hudColor(BandStatus::kGood);
  EXPECT_EQ(color(" mm").r, outside.r);  // 150 mm of path: outside [0, 1]
  EXPECT_EQ(color(" %").g, good.g);      // idle 0 %: within
  EXPECT_EQ(findText(list, "Left"), nullptr);
}

TEST(Hud, CornersAnchorsAndScale) {
  const LiveMetrics live = sample(true);
  HudConfig config;
  config.corner = HudCorner::kBottomRight;
  DrawList list;
  appendHud(live, LengthUnit::kMillimetre, nullptr, config, {1920, 1080}, list);
  const cv::Rect2f first = std::get<RectItem>(list.items[0]).rect;
  EXPECT_NEAR(first.br().x, 1920 - 24, 0.5);
  config.anchor_px = cv::Point2f(500, 300);
  config.opacity = 0.5f;
  list.items.clear();
  appendHud(live, LengthUnit::kMillimetre, nullptr, config, {1280, 720}, list);
  const RectItem& anchored = std::get<RectItem>(list.items[0]);
  EXPECT_EQ(anchored.rect.tl(), cv::Point2f(500, 300));
  EXPECT_NEAR(anchored.rect.width, 400 * 720 / 1080.0, 0.5);
  EXPECT_LT(anchored.fill.a, 0.4f);
  EXPECT_EQ(formatClock(3725.9), "1:02:05");
}

}  // namespace
}  // namespace lapar
