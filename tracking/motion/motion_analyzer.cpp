// analyzeRun: the final (report) values. The live MotionAnalyzer is in motion_live.cpp.
#include "tracking/motion/motion_analyzer.h"

#include <algorithm>
#include <cmath>

#include "tracking/motion/motion_filter.h"
#include "tracking/motion/motion_hull.h"

namespace lapar {

const ToolMetrics* ScopeMetrics::tool(const std::string& tool_id) const {
  for (const auto& [name, metrics] : tools)
    if (name == tool_id) return &metrics;
  return nullptr;
}

bool RunMetrics::hasMotion() const {
  for (const auto& [name, metrics] : task.tools)
    if (metrics[Metric::kMeanSpeed]) return true;
  return false;
}

namespace {

struct CleanTrack {
  std::string tool;
  std::vector<TipSample> rows;  // time order, one row per timestamp
  std::vector<MotionSample> series;
  ToolQuality quality;
};

// Sorts rows into time order and merges rows that share a timestamp (visible positions
// averaged; visible wins over not visible).
std::vector<TipSample> orderAndMerge(const ToolTrack& track, ToolQuality& q) {
  std::vector<TipSample> rows = track.samples;
  for (size_t i = 1; i < rows.size(); ++i) q.out_of_order += rows[i].t_s < rows[i - 1].t_s;
  std::stable_sort(rows.begin(), rows.end(),
                   [](const TipSample& a, const TipSample& b) { return a.t_s < b.t_s; });
  std::vector<TipSample> merged;
  int visible_in_merge = 0;
  for (const TipSample& r : rows) {
    if (merged.empty() || r.t_s != merged.back().t_s) {
      merged.push_back(r);
      visible_in_merge = r.visible;
      continue;
    }
    ++q.duplicates_merged;
    TipSample& m = merged.back();
    if (!r.visible) continue;
    ++visible_in_merge;
    m.p = m.visible ? m.p + (r.p - m.p) * (1.0 / visible_in_merge) : r.p;
    m.visible = true;
  }
  return merged;
}

void describeIntervals(const std::vector<TipSample>& rows, double gap_s, ToolQuality& q) {
  std::vector<double> intervals;
  double prev = 0;
  bool has_prev = false;
  for (const TipSample& r : rows) {
    if (!r.visible) continue;
    ++q.visible_samples;
    if (has_prev) {
      const double dt = r.t_s - prev;
      if (dt > gap_s) {
        ++q.gaps;
        q.longest_gap_s = std::max(q.longest_gap_s, dt);
      } else {
        intervals.push_back(dt);
      }
    }
    prev = r.t_s;
    has_prev = true;
  }
  if (intervals.empty()) return;
  const auto [lo, hi] = std::minmax_element(intervals.begin(), intervals.end());
  q.min_interval_s = *lo;
  q.max_interval_s = *hi;
  std::vector<double> sorted = intervals;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  q.median_interval_s = sorted[sorted.size() / 2];
  for (const double dt : intervals)
    q.irregular_intervals += std::abs(dt - q.median_interval_s) > 0.25 * q.median_interval_s;
}

// Splits the visible samples into gap-free segments, smooths and differentiates each.
std::vector<MotionSample> smoothAndDifferentiate(const std::vector<TipSample>& rows,
                                                 const MotionSettings& settings,
                                                 ToolQuality& q) {
  std::vector<MotionSample> series;
  DerivativeWindow window(settings.derivative_window_s);
  std::vector<double> t;
  std::vector<cv::Point3d> z;
  int segment = 0;
  const auto flush = [&] {
    if (t.empty()) return;
    const auto smoothed =
        smoothSegment(t, z, settings.process_noise_q, settings.measurement_noise_r);
    for (size_t i = 0; i < t.size(); ++i) window.push(t[i], smoothed[i], segment, series);
    window.finish(series);
    ++q.segments;
    q.short_segments += static_cast<int64_t>(t.size()) < kMinDerivativeSamples;
    ++segment;
    t.clear();
    z.clear();
  };
  for (const TipSample& r : rows) {
    if (!r.visible) continue;
    if (!t.empty() && r.t_s - t.back() > settings.gap_s) flush();
    t.push_back(r.t_s);
    z.push_back(r.p);
  }
  flush();
  return series;
}

// The samples of [s, e], cut exactly at its ends by interpolation inside a segment.
std::vector<MotionSample> clip(const std::vector<MotionSample>& series, double s, double e) {
  std::vector<MotionSample> out;
  auto it = std::lower_bound(series.begin(), series.end(), s,
                             [](const MotionSample& m, double t) { return m.t_s < t; });
  size_t i = it == series.begin() ? 0 : static_cast<size_t>(it - series.begin()) - 1;
  for (; i < series.size(); ++i) {
    const MotionSample& cur = series[i];
    const MotionSample* prev = i > 0 ? &series[i - 1] : nullptr;
    const bool joined = prev && prev->segment == cur.segment;
    if (joined && prev->t_s < s && cur.t_s > s) out.push_back(interpolate(*prev, cur, s));
    if (cur.t_s >= s && cur.t_s <= e) out.push_back(cur);
    if (joined && prev->t_s < e && cur.t_s > e) out.push_back(interpolate(*prev, cur, e));
    if (cur.t_s > e) break;
  }
  return out;
}

double workingVolume(const std::vector<MotionSample>& samples, bool has_depth) {
  if (has_depth) {
    std::vector<cv::Point3d> p;
    p.reserve(samples.size());
    for (const MotionSample& s : samples) p.push_back(s.p);
    return convexHullVolume(p);
  }
  std::vector<cv::Point2d> p;
  p.reserve(samples.size());
  for (const MotionSample& s : samples) p.emplace_back(s.p.x, s.p.y);
  return convexHullArea(p);
}

struct Context {
  const MotionSettings& settings;
  const HandAssignment& hands;
  bool has_depth;
  double idle_speed, prominence;
};

ToolMetrics toolScope(const CleanTrack& track, double s, double e, const Context& c) {
  const auto trocar = c.settings.trocar.find(track.tool);
  MetricAccumulator acc(c.idle_speed, c.prominence, c.has_depth,
                        trocar == c.settings.trocar.end()
                            ? std::nullopt
                            : std::optional<cv::Point3d>(trocar->second));
  const std::vector<MotionSample> samples = clip(track.series, s, e);
  for (const MotionSample& m : samples) acc.add(m);
  VisibilityAccumulator vis(s, e, c.settings.gap_s);
  for (const TipSample& r : track.rows) vis.add(r.t_s, r.visible);
  ToolMetrics m = acc.metrics(e - s, vis.outOfViewS(e));
  if (acc.samples() >= 2) m[Metric::kWorkingVolume] = workingVolume(samples, c.has_depth);
  return m;
}

// Pearson correlation of the two hands' speeds on the left hand's timestamps in [s, e].
void bimanual(ScopeMetrics& scope, const CleanTrack& left, const CleanTrack& right) {
  SpeedPairer pairer;
  PearsonAccumulator pearson;
  std::vector<SpeedPairer::Pair> pairs;
  const auto inScope = [&](const MotionSample& m) {
    return m.t_s >= scope.t_start_s && m.t_s <= scope.t_end_s;
  };
  size_t i = 0, j = 0;
  while (i < left.series.size() || j < right.series.size()) {
    const bool take_left = j >= right.series.size() ||
                           (i < left.series.size() && left.series[i].t_s <= right.series[j].t_s);
    if (take_left) {
      if (inScope(left.series[i])) pairer.addLeft(left.series[i], pairs);
      ++i;
    } else {
      if (inScope(right.series[j])) pairer.addRight(right.series[j], pairs);
      ++j;
    }
    for (const auto& p : pairs) pearson.add(p.left, p.right);
    pairs.clear();
  }
  scope.bimanual_pairs = pearson.count();
  scope.bimanual_dexterity = pearson.correlation();
  if (!scope.bimanual_dexterity)
    scope.bimanual_note = pearson.count() < 3
                              ? "not enough data: fewer than 3 common timestamps"
                              : "undefined: a hand's speed does not vary";
}

ScopeMetrics scopeMetrics(const std::string& id, double s, double e,
                          const std::vector<CleanTrack>& tracks, const Context& c) {
  ScopeMetrics scope;
  scope.id = id;
  scope.t_start_s = s;
  scope.t_end_s = e;
  const CleanTrack* left = nullptr;
  const CleanTrack* right = nullptr;
  for (const CleanTrack& t : tracks) {
    scope.tools.emplace_back(t.tool, toolScope(t, s, e, c));
    if (t.tool == c.hands.left) left = &t;
    if (t.tool == c.hands.right) right = &t;
  }
  if (!left || !right) {
    scope.bimanual_note = "needs both hands' tools (\"" + c.hands.left + "\" and \"" +
                          c.hands.right + "\")";
    return scope;
  }
  scope.dominant = *scope.tool(c.hands.dominant());
  scope.non_dominant = *scope.tool(c.hands.nonDominant());
  scope.average = averageOf(*scope.dominant, *scope.non_dominant);
  bimanual(scope, *left, *right);
  return scope;
}

}  // namespace

RunMetrics analyzeRun(const TrackSet& tracks, const std::vector<StepSpan>& steps,
                      const MotionSettings& settings, const HandAssignment& hands) {
  RunMetrics run;
  run.unit = tracks.unit;
  run.has_depth = tracks.has_depth;
  run.settings = settings;
  run.hands = hands;
  run.idle_speed = idleSpeed(settings, tracks.unit);
  run.notes = tracks.notes;
  const Context context{settings, hands, tracks.has_depth, run.idle_speed,
                        movementProminence(settings, tracks.unit)};

  std::vector<CleanTrack> clean;
  double t0 = INFINITY, t1 = -INFINITY;
  for (const ToolTrack& track : tracks.tools) {
    CleanTrack c;
    c.tool = track.tool;
    c.quality.tool = track.tool;
    c.quality.rows = static_cast<int64_t>(track.samples.size());
    c.rows = orderAndMerge(track, c.quality);
    describeIntervals(c.rows, settings.gap_s, c.quality);
    c.series = smoothAndDifferentiate(c.rows, settings, c.quality);
    if (!c.rows.empty()) {
      t0 = std::min(t0, c.rows.front().t_s);
      t1 = std::max(t1, c.rows.back().t_s);
    }
    clean.push_back(std::move(c));
  }
  if (!(t1 >= t0)) t0 = t1 = 0;
  run.task = scopeMetrics("task", t0, t1, clean, context);
  for (const StepSpan& step : steps)
    run.steps.push_back(scopeMetrics(step.id, step.t_start_s, step.t_end_s, clean, context));
  for (CleanTrack& c : clean) {
    run.quality.push_back(c.quality);
    run.series.push_back({c.tool, std::move(c.series)});
  }
  return run;
}

}  // namespace lapar
