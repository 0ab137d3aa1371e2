#pragma once
// Motion metrics of a training run (docs/METRICS.md), per instrument, per task and per lesson
// step, for the dominant and non-dominant hand and their average, plus bimanual dexterity.
//
//   analyzeRun(tracks, steps, settings, hands)  the report's final values: each gap-free
//       segment is Kalman-filtered forward and RTS-smoothed backward, then differentiated
//       (motion_derivatives.h); irregular sampling, gaps, duplicated and out-of-order
//       timestamps are handled and counted in RunMetrics::quality.
//   MotionAnalyzer  the live values: the same chain with the forward filter only, constant
//       cost per sample and bounded memory (optionally recording the raw samples so finish()
//       can produce the final values at the end of the run). Values lag by half the derivative
//       window (0.1 s) plus one sample (duplicates are merged before a sample is used).
//
// Lengths are in the tracks' unit (mm or px); metrics that need depth are nullopt in 2D.
// Does NOT read files (motion_tracks.h) or draw (lesson/draw/hud.h, the report).

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tracking/motion/motion_accumulators.h"
#include "tracking/motion/motion_tracks.h"
#include "tracking/motion/motion_types.h"
#include "tracking/scene_state.h"

namespace lapar {

// Which tool ids are the hands, and which hand is dominant.
struct HandAssignment {
  std::string left = "left", right = "right";
  bool right_dominant = true;
  const std::string& dominant() const { return right_dominant ? right : left; }
  const std::string& nonDominant() const { return right_dominant ? left : right; }
};

// What was done to one tool's samples before the metrics (the report shows it).
struct ToolQuality {
  std::string tool;
  int64_t rows = 0, visible_samples = 0;
  int64_t duplicates_merged = 0;  // rows that shared a timestamp with the one before
  int64_t out_of_order = 0;       // rows whose time went back (sorted into place)
  int64_t segments = 0, short_segments = 0;  // short: fewer samples than derivatives need
  int64_t gaps = 0;                          // intervals longer than the gap threshold
  double longest_gap_s = 0;
  double median_interval_s = 0, min_interval_s = 0, max_interval_s = 0;  // without gaps
  int64_t irregular_intervals = 0;  // off the median by more than 25 %
};

struct ScopeMetrics {
  std::string id;  // "task", or the step id
  double t_start_s = 0, t_end_s = 0;
  std::vector<std::pair<std::string, ToolMetrics>> tools;
  std::optional<ToolMetrics> dominant, non_dominant, average;  // when both hands are there
  std::optional<double> bimanual_dexterity;
  int64_t bimanual_pairs = 0;
  std::string bimanual_note;  // why it is missing
  const ToolMetrics* tool(const std::string& id) const;
};

struct ToolSeries {
  std::string tool;
  std::vector<MotionSample> samples;  // the smoothed trajectory with its derivatives
};

struct RunMetrics {
  LengthUnit unit = LengthUnit::kPixel;
  bool has_depth = false;
  double idle_speed = 0;  // in effect, unit / s
  MotionSettings settings;
  HandAssignment hands;
  ScopeMetrics task;
  std::vector<ScopeMetrics> steps;
  std::vector<ToolSeries> series;
  std::vector<ToolQuality> quality;
  std::vector<std::string> notes;
  // True when at least one tool had enough samples for speed, acceleration and jerk.
  bool hasMotion() const;
};

RunMetrics analyzeRun(const TrackSet& tracks, const std::vector<StepSpan>& steps,
                      const MotionSettings& settings, const HandAssignment& hands);

// The last 10 s of one tool's speed in 0.1 s bins (means), for the HUD's sparkline.
class SpeedHistory {
 public:
  static constexpr int kBins = 100;
  static constexpr double kBinS = 0.1;
  void add(double t_s, double speed);
  // Oldest first, ending at the bin of now_s; NaN where there was no sample.
  std::array<float, kBins> values(double now_s) const;

 private:
  std::array<double, kBins> sum_{};
  std::array<int, kBins> count_{};
  std::array<int64_t, kBins> bin_{};
  bool any_ = false;
};

struct LiveToolMetrics {
  std::string tool;
  ToolMetrics task, step;  // working volume: final values only
  double speed = 0;        // the latest speed (lagging by half the derivative window)
  bool visible = false;    // as of the tool's latest row
  double unseen_for_s = 0; // how long it has not been seen (0 when visible)
  std::array<float, SpeedHistory::kBins> speed_history{};
};

struct LiveMetrics {
  double t_s = 0, elapsed_s = 0, step_elapsed_s = 0;
  std::string step;  // the current step id, empty before any
  std::vector<LiveToolMetrics> tools;
  std::optional<double> bimanual_dexterity, step_bimanual_dexterity;
  const LiveToolMetrics* tool(const std::string& id) const;
};

class MotionAnalyzer {
 public:
  MotionAnalyzer(LengthUnit unit, bool has_depth, const MotionSettings& settings,
                 const HandAssignment& hands = {}, bool record = false);
  ~MotionAnalyzer();
  MotionAnalyzer(MotionAnalyzer&&) noexcept;
  MotionAnalyzer& operator=(MotionAnalyzer&&) noexcept;

  // One sample of one tool; each tool's samples in time order (late ones are dropped and
  // counted). Constant cost.
  void add(const std::string& tool, const TipSample& sample);
  // Every tool of a frame (tip_mm when the unit is mm: a tool without it counts as not seen).
  void add(const SceneState& scene);
  // Starts a lesson step at t_s: the step values restart.
  void beginStep(const std::string& id, double t_s);

  LiveMetrics live() const;
  int64_t droppedOutOfOrder() const;
  // Final values of everything added so far (needs record = true; throws lapar::Error else).
  RunMetrics finish() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lapar
