// Cost of the motion metrics: final values of a one-hour, 60 Hz, two-instrument run
// (target <= 1 s), the live update per sample (target <= 5 us), and the live analyser's memory
// over an hour (bounded: its resident size must not grow with the run).
//   ./build/bench/metrics_bench
#include <benchmark/benchmark.h>

#include <cmath>
#include <fstream>

#include <opencv2/core.hpp>

#include "tracking/motion/motion_analyzer.h"

namespace lapar {
namespace {

constexpr double kRate = 60, kSeconds = 3600;

// Two hands on wandering 3D paths with 0.14 mm jitter, a few seconds out of view now and then.
const TrackSet& hourRun() {
  static const TrackSet set = [] {
    TrackSet s;
    s.source = "bench";
    s.unit = LengthUnit::kMillimetre;
    s.has_depth = true;
    cv::RNG rng(1);
    for (const char* tool : {"left", "right"}) {
      ToolTrack t{tool, {}};
      const double k = tool[0] == 'l' ? 1.0 : 1.3;
      for (int i = 0; i < kRate * kSeconds; ++i) {
        const double time = i / kRate;
        const bool seen = std::fmod(time, 97.0) > 3.0;
        const cv::Point3d p(40 * std::sin(0.31 * k * time) + 10 * std::sin(1.7 * time),
                            25 * std::cos(0.23 * k * time), 80 + 10 * std::sin(0.05 * time));
        t.samples.push_back({time, p + cv::Point3d(rng.gaussian(0.14), rng.gaussian(0.14),
                                                   rng.gaussian(0.14)), seen});
      }
      s.tools.push_back(std::move(t));
    }
    return s;
  }();
  return set;
}

void BM_FinalValuesOneHourTwoTools(benchmark::State& state) {
  const TrackSet& run = hourRun();
  const std::vector<StepSpan> steps = {{"a", 0, 1200}, {"b", 1200, 2400}, {"c", 2400, 3600}};
  for (auto _ : state) {
    RunMetrics m = analyzeRun(run, steps, MotionSettings{}, HandAssignment{});
    benchmark::DoNotOptimize(m);
  }
  state.counters["samples"] = 2 * kRate * kSeconds;
}
BENCHMARK(BM_FinalValuesOneHourTwoTools)->Unit(benchmark::kMillisecond)->Iterations(3);

long residentKb() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * 4;
}

// One live update per sample (both hands, an hour), with live() read once per frame as the
// HUD does. Reports the cost per sample and the resident memory growth over the hour.
void BM_LiveUpdateOneHour(benchmark::State& state) {
  const TrackSet& run = hourRun();
  const size_t n = run.tools[0].samples.size();
  for (auto _ : state) {
    MotionAnalyzer live(LengthUnit::kMillimetre, true, MotionSettings{});
    const long before = residentKb();
    long after_minute = 0;
    for (size_t i = 0; i < n; ++i) {
      live.add("left", run.tools[0].samples[i]);
      live.add("right", run.tools[1].samples[i]);
      if (i == 60 * 60) after_minute = residentKb();
    }
    state.counters["rss_growth_first_minute_kB"] = static_cast<double>(after_minute - before);
    state.counters["rss_growth_rest_of_hour_kB"] = static_cast<double>(residentKb() - after_minute);
  }
  state.SetItemsProcessed(state.iterations() * 2 * static_cast<int64_t>(n));
}
BENCHMARK(BM_LiveUpdateOneHour)->Unit(benchmark::kMillisecond)->Iterations(1);

// live(): what the HUD reads once per frame.
void BM_LiveValuesPerFrame(benchmark::State& state) {
  const TrackSet& run = hourRun();
  MotionAnalyzer live(LengthUnit::kMillimetre, true, MotionSettings{});
  for (size_t i = 0; i < 6000; ++i) {
    live.add("left", run.tools[0].samples[i]);
    live.add("right", run.tools[1].samples[i]);
  }
  for (auto _ : state) benchmark::DoNotOptimize(live.live());
}
BENCHMARK(BM_LiveValuesPerFrame)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace lapar
