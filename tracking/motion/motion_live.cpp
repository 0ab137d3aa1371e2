// The live MotionAnalyzer: per tool, the forward Kalman filter, the streaming derivative
// window and the scope accumulators, all of fixed size. analyzeRun is in motion_analyzer.cpp.
#include <cmath>
#include <limits>

#include "media/error.h"
#include "tracking/motion/motion_analyzer.h"
#include "tracking/motion/motion_filter.h"

namespace lapar {

void SpeedHistory::add(double t_s, double speed) {
  const int64_t bin = static_cast<int64_t>(std::floor(t_s / kBinS));
  const int slot = static_cast<int>(((bin % kBins) + kBins) % kBins);
  if (!any_ || bin_[slot] != bin) {
    bin_[slot] = bin;
    sum_[slot] = 0;
    count_[slot] = 0;
  }
  sum_[slot] += speed;
  ++count_[slot];
  any_ = true;
}

std::array<float, SpeedHistory::kBins> SpeedHistory::values(double now_s) const {
  std::array<float, kBins> out;
  const int64_t now_bin = static_cast<int64_t>(std::floor(now_s / kBinS));
  for (int i = 0; i < kBins; ++i) {
    const int64_t bin = now_bin - (kBins - 1) + i;
    const int slot = static_cast<int>(((bin % kBins) + kBins) % kBins);
    out[i] = any_ && bin_[slot] == bin && count_[slot] > 0
                 ? static_cast<float>(sum_[slot] / count_[slot])
                 : std::numeric_limits<float>::quiet_NaN();
  }
  return out;
}

const LiveToolMetrics* LiveMetrics::tool(const std::string& id) const {
  for (const LiveToolMetrics& t : tools)
    if (t.tool == id) return &t;
  return nullptr;
}

namespace {

constexpr double kOpenEnd = std::numeric_limits<double>::infinity();

struct ToolStream {
  ToolStream(const std::string& id, const MotionSettings& s, double idle, double prominence,
             bool has_depth, double start_s)
      : tool(id),
        filter(s.process_noise_q, s.measurement_noise_r),
        window(s.derivative_window_s),
        trocar(s.trocar.count(id) ? std::optional<cv::Point3d>(s.trocar.at(id)) : std::nullopt),
        task(idle, prominence, has_depth, trocar),
        step(idle, prominence, has_depth, trocar),
        task_vis(start_s, kOpenEnd, s.gap_s),
        step_vis(start_s, kOpenEnd, s.gap_s) {}

  std::string tool;
  KalmanCv filter;
  DerivativeWindow window;
  std::optional<cv::Point3d> trocar;
  MetricAccumulator task, step;
  VisibilityAccumulator task_vis, step_vis;
  SpeedHistory history;
  std::vector<TipSample> recorded;

  bool has_pending = false;
  TipSample pending;
  int pending_visible = 0;
  bool in_segment = false;
  int segment = -1;
  double last_visible_t = 0, last_row_t = 0;
  bool last_row_visible = false, has_row = false, ever_visible = false;
  double speed = 0;
};

}  // namespace

struct MotionAnalyzer::Impl {
  LengthUnit unit;
  bool has_depth;
  MotionSettings settings;
  HandAssignment hands;
  bool record;
  double idle, prominence;
  std::vector<ToolStream> tools;
  std::vector<MotionSample> out;  // reused
  std::vector<SpeedPairer::Pair> pairs;
  SpeedPairer pairer;
  PearsonAccumulator task_pearson, step_pearson;
  bool started = false;
  double t_start = 0, t_now = 0;
  std::string step_id;
  double step_start = 0;
  std::vector<StepSpan> steps;
  int64_t dropped = 0;

  ToolStream& stream(const std::string& id, double t_s) {
    for (ToolStream& t : tools)
      if (t.tool == id) return t;
    if (!started) t_start = t_s;
    tools.emplace_back(id, settings, idle, prominence, has_depth, started ? t_start : t_s);
    ToolStream& t = tools.back();
    if (!step_id.empty()) t.step_vis = VisibilityAccumulator(step_start, kOpenEnd, settings.gap_s);
    return t;
  }

  void add(const std::string& id, const TipSample& s) {
    ToolStream& t = stream(id, s.t_s);
    started = true;
    t_now = std::max(t_now, s.t_s);
    if (t.has_pending && s.t_s < t.pending.t_s) {
      ++dropped;
      return;
    }
    if (record) t.recorded.push_back(s);
    if (t.has_pending && s.t_s == t.pending.t_s) {
      merge(t, s);
      return;
    }
    if (t.has_pending) process(t, t.pending);
    t.pending = s;
    t.pending_visible = s.visible;
    t.has_pending = true;
  }

  static void merge(ToolStream& t, const TipSample& s) {
    if (!s.visible) return;
    ++t.pending_visible;
    t.pending.p = t.pending.visible ? t.pending.p + (s.p - t.pending.p) * (1.0 / t.pending_visible)
                                    : s.p;
    t.pending.visible = true;
  }

  void process(ToolStream& t, const TipSample& s) {
    t.task_vis.add(s.t_s, s.visible);
    t.step_vis.add(s.t_s, s.visible);
    t.has_row = true;
    t.last_row_t = s.t_s;
    t.last_row_visible = s.visible;
    if (!s.visible) return;
    out.clear();
    if (t.in_segment && s.t_s - t.last_visible_t > settings.gap_s) {
      t.window.finish(out);
      t.in_segment = false;
    }
    cv::Point3d p = s.p;
    if (!t.in_segment) {
      ++t.segment;
      t.filter.reset(s.p);
      t.in_segment = true;
    } else {
      p = t.filter.update(s.t_s - t.last_visible_t, s.p);
    }
    t.last_visible_t = s.t_s;
    t.ever_visible = true;
    t.window.push(s.t_s, p, t.segment, out);
    for (const MotionSample& m : out) route(t, m);
  }

  void route(ToolStream& t, const MotionSample& m) {
    t.task.add(m);
    if (!step_id.empty() && m.t_s >= step_start) t.step.add(m);
    if (m.has_derivatives) {
      t.history.add(m.t_s, m.speed);
      t.speed = m.speed;
    }
    pairs.clear();
    if (t.tool == hands.left) pairer.addLeft(m, pairs);
    if (t.tool == hands.right) pairer.addRight(m, pairs);
    for (const auto& p : pairs) {
      task_pearson.add(p.left, p.right);
      if (!step_id.empty() && p.t_s >= step_start) step_pearson.add(p.left, p.right);
    }
  }

  LiveToolMetrics liveOf(const ToolStream& t) const {
    LiveToolMetrics l;
    l.tool = t.tool;
    l.task = t.task.metrics(t_now - t_start, t.task_vis.outOfViewS(t_now));
    if (!step_id.empty()) l.step = t.step.metrics(t_now - step_start, t.step_vis.outOfViewS(t_now));
    l.speed = t.speed;
    l.visible = t.has_row && t.last_row_visible && t_now - t.last_row_t <= settings.gap_s;
    l.unseen_for_s = l.visible ? 0 : t_now - (t.ever_visible ? t.last_visible_t : t_start);
    l.speed_history = t.history.values(t_now);
    return l;
  }
};

MotionAnalyzer::MotionAnalyzer(LengthUnit unit, bool has_depth, const MotionSettings& settings,
                               const HandAssignment& hands, bool record)
    : impl_(std::make_unique<Impl>()) {
  impl_->unit = unit;
  impl_->has_depth = has_depth;
  impl_->settings = settings;
  impl_->hands = hands;
  impl_->record = record;
  impl_->idle = idleSpeed(settings, unit);
  impl_->prominence = movementProminence(settings, unit);
}

MotionAnalyzer::~MotionAnalyzer() = default;
MotionAnalyzer::MotionAnalyzer(MotionAnalyzer&&) noexcept = default;
MotionAnalyzer& MotionAnalyzer::operator=(MotionAnalyzer&&) noexcept = default;

void MotionAnalyzer::add(const std::string& tool, const TipSample& sample) {
  impl_->add(tool, sample);
}

void MotionAnalyzer::add(const SceneState& scene) {
  const double t_s = static_cast<double>(scene.pts_us) * 1e-6;
  const bool mm = impl_->unit == LengthUnit::kMillimetre;
  for (const ToolState& tool : scene.tools) {
    TipSample s;
    s.t_s = t_s;
    s.visible = tool.visibility == ToolVisibility::kVisible && (!mm || tool.tip_mm);
    if (s.visible) s.p = mm ? *tool.tip_mm : cv::Point3d(tool.tip_px.x, tool.tip_px.y, 0);
    impl_->add(tool.id, s);
  }
}

void MotionAnalyzer::beginStep(const std::string& id, double t_s) {
  Impl& d = *impl_;
  if (!d.step_id.empty() && !d.steps.empty()) d.steps.back().t_end_s = t_s;
  d.step_id = id;
  d.step_start = t_s;
  d.steps.push_back({id, t_s, t_s});
  d.step_pearson = PearsonAccumulator();
  for (ToolStream& t : d.tools) {
    t.step = MetricAccumulator(d.idle, d.prominence, d.has_depth, t.trocar);
    t.step_vis = VisibilityAccumulator(t_s, kOpenEnd, d.settings.gap_s);
    if (t.has_row) t.step_vis.add(t.last_row_t, t.last_row_visible);
  }
}

LiveMetrics MotionAnalyzer::live() const {
  const Impl& d = *impl_;
  LiveMetrics l;
  l.t_s = d.t_now;
  l.elapsed_s = d.started ? d.t_now - d.t_start : 0;
  l.step = d.step_id;
  l.step_elapsed_s = d.step_id.empty() ? 0 : d.t_now - d.step_start;
  for (const ToolStream& t : d.tools) l.tools.push_back(d.liveOf(t));
  l.bimanual_dexterity = d.task_pearson.correlation();
  if (!d.step_id.empty()) l.step_bimanual_dexterity = d.step_pearson.correlation();
  return l;
}

int64_t MotionAnalyzer::droppedOutOfOrder() const { return impl_->dropped; }

RunMetrics MotionAnalyzer::finish() const {
  const Impl& d = *impl_;
  if (!d.record)
    throw Error("MotionAnalyzer::finish: the analyser was made without recording the samples");
  TrackSet tracks;
  tracks.source = "live";
  tracks.unit = d.unit;
  tracks.has_depth = d.has_depth;
  for (const ToolStream& t : d.tools) tracks.tools.push_back({t.tool, t.recorded});
  std::vector<StepSpan> steps = d.steps;
  if (!steps.empty()) steps.back().t_end_s = d.t_now;
  std::erase_if(steps, [](const StepSpan& s) { return !(s.t_end_s > s.t_start_s); });
  return analyzeRun(tracks, steps, d.settings, d.hands);
}

}  // namespace lapar
