// Cost of the live HUD at 1080p on the current GL driver (llvmpipe here; run with
// LP_NUM_THREADS=0 for single-threaded CPU cost): drawing a frame with the HUD against the same
// frame without it (target: the difference <= 1 ms), plus the HUD's layout on the CPU.
// Each drawing benchmark ends with glFinish so llvmpipe's deferred rasterisation is counted.
//   LP_NUM_THREADS=0 ./build/bench/hud_bench
#include <benchmark/benchmark.h>

#include <cmath>

#include <epoxy/gl.h>

#include "lesson/hud.h"
#include "render/compositor.h"
#include "render/gl_context.h"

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
    return Compositor(o);
  }();
  return c;
}

void BM_HudLayout(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(hud());
}
BENCHMARK(BM_HudLayout)->Unit(benchmark::kMicrosecond);

void drawFrame(benchmark::State& state, bool with_hud) {
  Compositor& c = compositor();
  const DrawList list = with_hud ? hud() : DrawList{};
  for (auto _ : state) {
    c.beginFrame(kSize);
    c.draw(list);
    glFinish();
  }
}

void BM_Frame1080pWithoutHud(benchmark::State& state) { drawFrame(state, false); }
BENCHMARK(BM_Frame1080pWithoutHud)->Unit(benchmark::kMillisecond);

void BM_Frame1080pWithHud(benchmark::State& state) { drawFrame(state, true); }
BENCHMARK(BM_Frame1080pWithHud)->Unit(benchmark::kMillisecond);

// The HUD as `lapar play` would redo it: layout from fresh values and draw, every frame.
void BM_Frame1080pHudLayoutAndDraw(benchmark::State& state) {
  Compositor& c = compositor();
  for (auto _ : state) {
    c.beginFrame(kSize);
    c.draw(hud());
    glFinish();
  }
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
  for (auto _ : state) {
    c.beginFrame(kSize);
    c.draw(list);
    glFinish();
  }
}
BENCHMARK(BM_Frame1080pHudPart)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace lapar
