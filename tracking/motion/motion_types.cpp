#include "tracking/motion/motion_types.h"

#include <cmath>

#include "media/error.h"

namespace lapar {

std::string toString(LengthUnit unit) { return unit == LengthUnit::kMillimetre ? "mm" : "px"; }

namespace {

struct MetricInfo {
  const char* key;
  const char* label;
};

constexpr std::array<MetricInfo, kMetricCount> kMetricInfo = {{
    {"time_s", "Time"},
    {"path_length", "Path length"},
    {"depth", "Depth"},
    {"mean_speed", "Mean speed"},
    {"mean_acceleration", "Mean acceleration"},
    {"mean_jerk", "Mean jerk"},
    {"motion_smoothness", "Motion smoothness"},
    {"normalised_jerk", "Normalised jerk"},
    {"log_dimensionless_jerk", "Log dimensionless jerk"},
    {"idle_time_pct", "Idle time"},
    {"economy_of_area", "Economy of area"},
    {"economy_of_volume", "Economy of volume"},
    {"number_of_movements", "Number of movements"},
    {"distance_efficiency", "Distance efficiency"},
    {"out_of_view_pct", "Out of view"},
    {"working_volume", "Working volume"},
}};

}  // namespace

std::string metricKey(Metric metric) { return kMetricInfo[static_cast<int>(metric)].key; }
std::string metricLabel(Metric metric) { return kMetricInfo[static_cast<int>(metric)].label; }

std::optional<Metric> metricFromKey(const std::string& key) {
  for (const Metric m : allMetrics())
    if (metricKey(m) == key) return m;
  return std::nullopt;
}

std::string metricUnit(Metric metric, LengthUnit unit, bool has_depth) {
  const std::string l = toString(unit);
  switch (metric) {
    case Metric::kTime: return "s";
    case Metric::kPathLength:
    case Metric::kDepth: return l;
    case Metric::kMeanSpeed: return l + "/s";
    case Metric::kMeanAcceleration: return l + "/s^2";
    case Metric::kMeanJerk: return l + "/s^3";
    case Metric::kMotionSmoothness: return l + "/s^2.5";
    case Metric::kIdleTimePct:
    case Metric::kOutOfViewPct: return "%";
    case Metric::kNumberOfMovements: return "count";
    case Metric::kWorkingVolume: return l + (has_depth ? "^3" : "^2");
    default: return "";
  }
}

ToolMetrics averageOf(const ToolMetrics& a, const ToolMetrics& b) {
  ToolMetrics out;
  for (int i = 0; i < kMetricCount; ++i)
    if (a.values[i] && b.values[i]) out.values[i] = 0.5 * (*a.values[i] + *b.values[i]);
  if (!a.note.empty() || !b.note.empty()) out.note = "a hand has missing values";
  return out;
}

double idleSpeed(const MotionSettings& settings, LengthUnit unit) {
  if (settings.idle_speed) return *settings.idle_speed;
  if (unit == LengthUnit::kMillimetre) return 5.0;
  if (!settings.image_size)
    throw Error("the idle speed in pixels is 0.5 % of the image diagonal per second: "
                "give the image size or an idle speed");
  const cv::Size s = *settings.image_size;
  return 0.005 * std::hypot(s.width, s.height);
}

double movementProminence(const MotionSettings& settings, LengthUnit unit) {
  return settings.movement_prominence ? *settings.movement_prominence : idleSpeed(settings, unit);
}

}  // namespace lapar
