#pragma once
// The vocabulary of the motion metrics (docs/METRICS.md): the metrics themselves, their units,
// the settings of the smoothing and derivative chain, and one instrument's metric values.
// Used by the analyser, the report, the HUD and the reference bands alike, so every metric has
// one name and one unit everywhere. Does NOT compute anything (motion_analyzer.h does).

#include <array>
#include <map>
#include <optional>
#include <string>

#include <opencv2/core/types.hpp>

namespace lapar {

// Lengths are millimetres when the source is calibrated, else pixels; the unit always travels
// with the values.
enum class LengthUnit { kMillimetre, kPixel };
std::string toString(LengthUnit unit);  // "mm" / "px"

// Every per-instrument metric, in the order of the JSON, CSV and report.
enum class Metric {
  kTime,
  kPathLength,
  kDepth,
  kMeanSpeed,
  kMeanAcceleration,
  kMeanJerk,
  kMotionSmoothness,
  kNormalisedJerk,
  kLogDimensionlessJerk,
  kIdleTimePct,
  kEconomyOfArea,
  kEconomyOfVolume,
  kNumberOfMovements,
  kDistanceEfficiency,
  kOutOfViewPct,
  kWorkingVolume,
};
constexpr int kMetricCount = 16;
constexpr std::array<Metric, kMetricCount> allMetrics() {
  std::array<Metric, kMetricCount> all{};
  for (int i = 0; i < kMetricCount; ++i) all[i] = static_cast<Metric>(i);
  return all;
}

std::string metricKey(Metric metric);    // the JSON key: "path_length"
std::string metricLabel(Metric metric);  // for people: "Path length"
// The unit of a metric's values: "mm/s", "px^2", "%", "" for dimensionless ones. Working volume
// is an area when there is no depth.
std::string metricUnit(Metric metric, LengthUnit unit, bool has_depth);
std::optional<Metric> metricFromKey(const std::string& key);

// One instrument's (or hand's) metric values; nullopt = not available (no depth, not enough
// data, undefined such as an efficiency with no movement). Never 0 in place of "unknown".
struct ToolMetrics {
  std::array<std::optional<double>, kMetricCount> values;
  std::string note;  // why values are missing ("not enough data: ..."), empty when none are

  std::optional<double>& operator[](Metric m) { return values[static_cast<int>(m)]; }
  const std::optional<double>& operator[](Metric m) const { return values[static_cast<int>(m)]; }
};

// The mean of two hands' values, metric by metric (missing when either is).
ToolMetrics averageOf(const ToolMetrics& a, const ToolMetrics& b);

struct MotionSettings {
  // Constant-velocity Kalman filter per axis, state (position, velocity). Over an interval dt
  // it adds q * dt / 40 ms to the variance of both states (the thesis's Q = 0.1 per sample at
  // 25 Hz, made independent of the sample rate); r is the measurement variance (unit^2).
  double process_noise_q = 0.1;
  double measurement_noise_r = 0.49;
  // Derivatives: local cubic least squares (Savitzky-Golay on the actual timestamps) over
  // +-half this window around each sample.
  double derivative_window_s = 0.2;
  // Idle below this speed (length unit / s). Unset: 5 mm/s, or in pixels 0.5 % of the image
  // diagonal per second (then image_size is needed).
  std::optional<double> idle_speed;
  std::optional<cv::Size> image_size;
  // A movement is a speed peak above the idle speed that stands out from its neighbouring dips
  // by at least this much (unit / s); unset: the idle speed.
  std::optional<double> movement_prominence;
  // Consecutive visible samples further apart than this are a gap: the filters restart and the
  // time counts as out of view.
  double gap_s = 0.25;
  // Insertion (trocar) points per tool id, for depth along the instrument axis (3D only).
  std::map<std::string, cv::Point3d> trocar;
};

// The idle speed in effect (throws lapar::Error when pixels lack an image size).
double idleSpeed(const MotionSettings& settings, LengthUnit unit);
double movementProminence(const MotionSettings& settings, LengthUnit unit);

// The smallest number of samples in one gap-free segment that the derivatives need (a cubic).
constexpr int kMinDerivativeSamples = 4;

}  // namespace lapar
