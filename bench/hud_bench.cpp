// Cost of the live HUD at 1080p on the current GL driver (llvmpipe here; run with
// LP_NUM_THREADS=0 for single-threaded CPU cost): an export frame (1080p I420 video in, the
// composed I420 planes out, as `lapar render` does) with the HUD against the same frame without
// it (target: the difference <= 1 ms), plus the HUD's layout on the CPU.
// Each drawing benchmark ends with glFinish so llvmpipe's deferred rasterisation is counted.
//   LP_NUM_THREADS=0 ./build/bench/hud_bench
#include <benchmark/benchmark.h>

#include <cmath>

#include <epoxy/gl.h>

#include "lesson/draw/hud.h"
#include "render/compositor/compositor.h"
#include "render/gl/gl_context.h"

namespace lapar {
namespace {

const cv::Size kSize(1920, 1080);

GlContext& context() {
  static std::unique_ptr<GlContext> c = createHeadlessContext();
  return *c;
}

const LiveMetrics& live() {
  static const LiveMetrics values = [] {
    MotionAnalyzer analyzer(LengthUnit::kMillimetre, true, MotionSettings{});
    analyzer.beginStep("suture", 0);
    for (int i = 0; i < 1200; ++i) {
      const double t = i / 60.0;
      analyzer.add("left", {t, {30 * std::cos(t), 20 * std::sin(1.3 * t), 80}, t < 18});
      analyzer.add("right", {t, {25 * std::sin(0.7 * t), 30 * std::cos(t), 85}, true});
    }
    return analyzer.live();
  }();
  return values;
}

DrawList hud() {
  static const ReferenceBands bands = parseReferenceBands(
      R"({"metrics": {"path_length": {"good": [0, 400]}, "idle_time_pct": {"good": [0, 20]}}})",
      "bench");
  DrawList list;
  appendHud(live(), LengthUnit::kMillimetre, &bands, HudConfig{}, kSize, list);
  return list;
}

Compositor& compositor() {
  static Compositor c = [] {
    context().makeCurrent();
    CompositorOptions o;
    o.width = kSize.width;
    o.height = kSize.height;
    o.rgba_output = false;  // export: only composeI420
    return Compositor(o);
  }();
  return c;
}

// A 1080p BT.709 video frame (a gradient; the HUD's cost does not depend on the picture).
const Frame& video() {
  static const Frame frame = [] {
    Frame f;
    f.yuv.y.create(kSize.height, kSize.width, CV_8UC1);
    for (int r = 0; r < kSize.height; ++r)
      for (int c = 0; c < kSize.width; ++c) f.yuv.y.at<uint8_t>(r, c) = 16 + (r + c) % 200;
    f.yuv.u = cv::Mat(kSize.height / 2, kSize.width / 2, CV_8UC1, cv::Scalar(120));
    f.yuv.v = cv::Mat(kSize.height / 2, kSize.width / 2, CV_8UC1, cv::Scalar(136));
    f.yuv.matrix = YuvMatrix::kBt709;
    return f;
  }();
  return frame;
}

void exportFrame(Compositor& c, const DrawList& list) {
  c.beginFrame(video());
  c.uploadBackground();
  c.draw(list);
  c.composeI420();
  glFinish();
}

void BM_HudLayout(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(hud());
}
BENCHMARK(BM_HudLayout)->Unit(benchmark::kMicrosecond);

// Per frame: rectangles drawn straight into the planes, overlay pixels blended into them.
void countStats(benchmark::State& state, const Compositor& c, const CompositorStats& before) {
  const double frames = static_cast<double>(c.stats().frames - before.frames);
  state.counters["direct_rects"] = (c.stats().direct_rects - before.direct_rects) / frames;
  state.counters["blended_px"] = (c.stats().blended_px - before.blended_px) / frames;
}

void drawFrame(benchmark::State& state, bool with_hud) {
  Compositor& c = compositor();
  const DrawList list = with_hud ? hud() : DrawList{};
  const CompositorStats before = c.stats();
  for (auto _ : state) exportFrame(c, list);
  countStats(state, c, before);
}

void BM_Frame1080pWithoutHud(benchmark::State& state) { drawFrame(state, false); }
BENCHMARK(BM_Frame1080pWithoutHud)->Unit(benchmark::kMillisecond);

void BM_Frame1080pWithHud(benchmark::State& state) { drawFrame(state, true); }
BENCHMARK(BM_Frame1080pWithHud)->Unit(benchmark::kMillisecond);

// The HUD as `lapar play` would redo it: layout from fresh values and draw, every frame.
void BM_Frame1080pHudLayoutAndDraw(benchmark::State& state) {
  Compositor& c = compositor();
  for (auto _ : state) exportFrame(c, hud());
}
BENCHMARK(BM_Frame1080pHudLayoutAndDraw)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace lapar

namespace lapar {
namespace {

// The HUD's items by kind (0 = panels, 1 = text, 2 = sparklines), to see where the time goes.
void BM_Frame1080pHudPart(benchmark::State& state) {
  Compositor& c = compositor();
  DrawList list;
  for (const DrawItem& item : hud().items) {
    const int kind = std::holds_alternative<RectItem>(item)   ? 0
                     : std::holds_alternative<TextItem>(item) ? 1
                                                              : 2;
    if (kind == state.range(0)) list.items.push_back(item);
  }
  const CompositorStats before = c.stats();
  for (auto _ : state) exportFrame(c, list);
  countStats(state, c, before);
  

}
BENCHMARK(BM_Frame1080pHudPart)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace lapar
