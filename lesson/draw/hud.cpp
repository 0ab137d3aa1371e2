#include "lesson/draw/hud.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace lapar {
namespace {

// Layout at 1080p, in pixels; everything scales with the frame height.
constexpr float kMargin = 24, kPad = 16, kWidth = 400, kGap = 12;
constexpr float kLabelSize = 22, kValueSize = 26, kTitleSize = 24, kClockSize = 40;
constexpr float kRow = 38, kSparkHeight = 54, kRadius = 10;
const Color kPanel{0.05f, 0.07f, 0.09f, 0.62f};
const Color kLabel{0.78f, 0.82f, 0.86f, 1}, kWhite{1, 1, 1, 1};

std::string format(const char* pattern, double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), pattern, v);
  return buffer;
}

std::string lengthText(double v, LengthUnit unit) {
  if (unit == LengthUnit::kMillimetre && v >= 1000) return format("%.2f m", v / 1000);
  return format("%.0f ", v) + toString(unit);
}

std::string titleCase(std::string s) {
  if (!s.empty()) s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
  return s;
}

class Builder {
 public:
  Builder(const HudConfig& config, float scale, DrawList& out)
      : config_(config), s_(scale), out_(out) {}

  float px(float v) const { return v * s_; }

  void panel(const cv::Rect2f& r, Color fill = kPanel) {
    RectItem item;
    item.rect = r;
    item.fill = faded(fill, config_.opacity);
    item.corner_radius_px = px(kRadius);
    out_.items.emplace_back(item);
  }
  void text(const std::string& utf8, cv::Point2f at, float size, Color color,
            TextAlign align = TextAlign::kLeft) {
    TextItem t;
    t.utf8 = utf8;
    t.position = at;
    t.size_px = px(size);
    t.color = faded(color, config_.opacity);
    t.align = align;
    out_.items.push_back(t);
  }
  void line(std::vector<cv::Point2f> points, Color color, float width, float dash = 0) {
    if (points.size() < 2) return;
    PolylineItem l;
    l.points = std::move(points);
    l.color = faded(color, config_.opacity);
    l.width_px = px(width);
    l.dash_px = px(dash);
    l.gap_px = px(dash);
    out_.items.push_back(std::move(l));
  }
  // A label on the left and its value on the right of one row.
  void row(float x, float y, const std::string& label, const std::string& value, Color color) {
    text(label, {x + px(kPad), y}, kLabelSize, kLabel);
    text(value, {x + px(kWidth - kPad), y - px(2)}, kValueSize, color, TextAlign::kRight);
  }

 private:
  const HudConfig& config_;
  float s_;
  DrawList& out_;
};

struct ToolView {
  const LiveToolMetrics* tool;
  const ToolMetrics* metrics;  // the step's when a step runs, else the task's
};

float toolPanelHeight(const HudConfig& c) {
  float h = kPad + kTitleSize + 14;
  h += kRow * (c.show_path + c.show_speed + c.show_idle + c.show_smoothness);
  if (c.show_speed) h += kSparkHeight + 6;
  return h + kPad - 8;
}

void sparkline(Builder& b, const LiveToolMetrics& tool, const cv::Rect2f& area, double idle,
               Color color) {
  float top = static_cast<float>(4 * idle);
  for (const float v : tool.speed_history)
    if (!std::isnan(v)) top = std::max(top, v);
  top *= 1.1f;
  b.panel(area);
  const float y_idle = area.br().y - static_cast<float>(idle / top) * area.height;
  b.line({{area.x, y_idle}, {area.br().x, y_idle}}, {1, 0.78f, 0.3f, 0.8f}, 1.5f, 5);
  std::vector<cv::Point2f> points;
  const int n = SpeedHistory::kBins;
  for (int i = 0; i < n; ++i) {
    const float v = tool.speed_history[i];
    if (std::isnan(v)) {
      b.line(std::move(points), color, 2.5f);
      points.clear();
      continue;
    }
    points.emplace_back(area.x + area.width * i / (n - 1), area.br().y - v / top * area.height);
  }
  b.line(std::move(points), color, 2.5f);
}

void toolPanel(Builder& b, const ToolView& view, const LiveMetrics& live, LengthUnit unit,
               const ReferenceBands* bands, const HudConfig& c, cv::Point2f at) {
  const float w = b.px(kWidth);
  b.panel({at.x, at.y, w, b.px(toolPanelHeight(c))});
  const ToolMetrics& m = *view.metrics;
  const auto status = [&](Metric metric) {
    return hudColor(classify(bands ? bands->find(live.step, metricKey(metric)) : nullptr, m[metric]));
  };
  std::string title = titleCase(view.tool->tool);
  if (view.tool->tool == c.dominant) title += "  \xC2\xB7 dominant";
  b.text(title, {at.x + b.px(kPad), at.y + b.px(kPad - 4)}, kTitleSize, kWhite);
  float y = at.y + b.px(kPad + kTitleSize + 14);
  const std::string u = toString(unit);
  const auto value = [&](Metric metric, const auto& text) {
    return m[metric] ? text(*m[metric]) : std::string("\xE2\x80\x93");  // en dash
  };
  if (c.show_path) {
    b.row(at.x, y, "Path", value(Metric::kPathLength, [&](double v) { return lengthText(v, unit); }),
          status(Metric::kPathLength));
    y += b.px(kRow);
  }
  if (c.show_speed) {
    // A tool not seen for a while has no speed now, and one never located (no millimetres
    // from it yet) never had one: a dash, not a 0 that reads as "held still".
    const bool seen = view.tool->visible ||
                      (m[Metric::kMeanSpeed] && view.tool->unseen_for_s < c.out_of_view_after_s);
    b.row(at.x, y, "Speed",
          seen ? format("%.0f ", view.tool->speed) + u + "/s" : std::string("\xE2\x80\x93"),
          kWhite);
    y += b.px(kRow);
    const std::string mean =
        value(Metric::kMeanSpeed, [&](double v) { return "mean " + format("%.0f", v); });
    b.text(mean, {at.x + w - b.px(kPad), y - b.px(6)}, 18, status(Metric::kMeanSpeed),
           TextAlign::kRight);
    const cv::Rect2f area(at.x + b.px(kPad), y + b.px(18), w - b.px(2 * kPad), b.px(kSparkHeight - 18));
    sparkline(b, *view.tool, area, c.idle_speed, {0.45f, 0.8f, 1, 1});
    y += b.px(kSparkHeight + 6);
  }
  if (c.show_idle) {
    b.row(at.x, y, "Idle", value(Metric::kIdleTimePct, [](double v) { return format("%.0f %%", v); }),
          status(Metric::kIdleTimePct));
    y += b.px(kRow);
  }
  if (c.show_smoothness) {
    b.row(at.x, y, "Smoothness",
          value(Metric::kMotionSmoothness,
                [&](double v) { return format("%.0f ", v) + u + "\xC2\xB7s\xE2\x81\xBB\xC2\xB2\xC2\xB7\xE2\x81\xB5"; }),
          status(Metric::kMotionSmoothness));
  }
}

void warning(Builder& b, const std::string& tool, double unseen_s, cv::Size frame, int index) {
  const std::string message = "\xE2\x9A\xA0  " + titleCase(tool) + " instrument out of view (" +
                              format("%.0f", std::floor(unseen_s)) + " s)";
  const float size = 30;
  const float w = b.px(size) * 0.6f * static_cast<float>(message.size() - 2) + b.px(2 * kPad);
  const float h = b.px(size + 24);
  const cv::Rect2f r(frame.width / 2.0f - w / 2, b.px(kMargin) + index * (h + b.px(kGap)), w, h);
  b.panel(r, {0.72f, 0.08f, 0.06f, 0.88f});
  b.text(message, {r.x + r.width / 2, r.y + b.px(10)}, size, kWhite, TextAlign::kCenter);
}

}  // namespace

Color hudColor(BandStatus status) {
  switch (status) {
    case BandStatus::kGood: return {0.45f, 0.92f, 0.5f, 1};
    case BandStatus::kAcceptable: return {1, 0.8f, 0.25f, 1};
    case BandStatus::kOutside: return {1, 0.42f, 0.38f, 1};
    default: return kWhite;
  }
}

std::string formatClock(double seconds) {
  const long total = static_cast<long>(std::floor(std::max(0.0, seconds)));
  char buffer[32];
  if (total >= 3600)
    std::snprintf(buffer, sizeof(buffer), "%ld:%02ld:%02ld", total / 3600, total / 60 % 60, total % 60);
  else
    std::snprintf(buffer, sizeof(buffer), "%02ld:%02ld", total / 60, total % 60);
  return buffer;
}

void appendHud(const LiveMetrics& live, LengthUnit unit, const ReferenceBands* bands,
               const HudConfig& config, cv::Size frame, DrawList& out) {
  Builder b(config, config.scale * static_cast<float>(frame.height) / 1080.0f, out);
  std::vector<ToolView> views;
  const auto add = [&](const LiveToolMetrics& t) {
    views.push_back({&t, live.step.empty() ? &t.task : &t.step});
  };
  if (config.tools.empty()) {
    for (const LiveToolMetrics& t : live.tools) add(t);
  } else {
    for (const std::string& id : config.tools)
      if (const LiveToolMetrics* t = live.tool(id)) add(*t);
  }
  const float clock_h = config.show_clock ? b.px(kClockSize + 2 * kPad + (live.step.empty() ? 0 : 26)) : 0;
  const float tool_h = b.px(toolPanelHeight(config));
  const float total_h = clock_h + views.size() * (tool_h + b.px(kGap));
  const float w = b.px(kWidth), margin = b.px(kMargin);
  cv::Point2f at;
  if (config.anchor_px) {
    at = *config.anchor_px;
  } else {
    const bool right = config.corner == HudCorner::kTopRight || config.corner == HudCorner::kBottomRight;
    const bool bottom = config.corner == HudCorner::kBottomLeft || config.corner == HudCorner::kBottomRight;
    at = {right ? frame.width - margin - w : margin, bottom ? frame.height - margin - total_h : margin};
  }
  if (config.show_clock) {
    b.panel({at.x, at.y, w, clock_h - b.px(kGap)});
    b.text(formatClock(live.elapsed_s), {at.x + b.px(kPad), at.y + b.px(kPad - 8)}, kClockSize, kWhite);
    if (!live.step.empty())
      b.text("Step: " + live.step + "  " + formatClock(live.step_elapsed_s),
             {at.x + b.px(kPad), at.y + b.px(kPad + kClockSize)}, kLabelSize, kLabel);
    at.y += clock_h;
  }
  for (const ToolView& v : views) {
    toolPanel(b, v, live, unit, bands, config, at);
    at.y += tool_h + b.px(kGap);
  }
  if (!config.show_out_of_view) return;
  int warnings = 0;
  for (const ToolView& v : views)
    if (!v.tool->visible && v.tool->unseen_for_s >= config.out_of_view_after_s)
      warning(b, v.tool->tool, v.tool->unseen_for_s, frame, warnings++);
}

}  // namespace lapar
