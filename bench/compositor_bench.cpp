// Per-stage cost of the compositor at 1080p on the current GL driver (llvmpipe here): each
// benchmark ends with glFinish so llvmpipe's deferred rasterisation is counted.
//   ./build/bench/compositor_bench [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <epoxy/gl.h>

#include <opencv2/imgproc.hpp>

#include "render/compositor/color.h"
#include "render/compositor/compositor.h"
#include "render/compositor/i420_readback.h"
#include "render/compositor/overlay_blend.h"
#include "render/gl/gl_context.h"

namespace lapar {
namespace {

const cv::Size kSize(1920, 1080);

GlContext& context() {
  static std::unique_ptr<GlContext> c = createHeadlessContext();
  return *c;
}

Frame makeI420(cv::Size size, int seed) {
  cv::Mat bgr(size, CV_8UC3);
  cv::randu(bgr, cv::Scalar::all(0), cv::Scalar::all(255));
  cv::GaussianBlur(bgr, bgr, cv::Size(0, 0), 3.0 + seed);
  cv::Mat packed;
  cv::cvtColor(bgr, packed, cv::COLOR_BGR2YUV_I420);
  auto owner = std::make_shared<cv::Mat>(packed);
  const int w = size.width, h = size.height;
  Frame f;
  f.yuv.y = (*owner)(cv::Rect(0, 0, w, h));
  f.yuv.u = cv::Mat(h / 2, w / 2, CV_8UC1, owner->data + w * h);
  f.yuv.v = cv::Mat(h / 2, w / 2, CV_8UC1, owner->data + w * h * 5 / 4);
  f.yuv.matrix = YuvMatrix::kBt709;
  f.yuv.owner = owner;
  return f;
}

DrawList pipAndCaption(const Frame& pip, int64_t revision) {
  DrawList list;
  QuadItem quad;
  quad.image.key = "pip";
  quad.image.revision = revision;
  quad.image.frame = pip;
  quad.corners = pixelRectCorners(1240, 40, 640, 360);
  list.items.push_back(quad);
  PolylineItem border;
  border.points.assign(quad.corners.begin(), quad.corners.end());
  border.closed = true;
  border.width_px = 3;
  list.items.push_back(border);
  TextItem caption;
  caption.utf8 = "Pattern cutting: follow the marked circle";
  caption.size_px = 45;
  caption.align = TextAlign::kCenter;
  caption.position = {960, 960};
  caption.background = {0, 0, 0, 0.6f};
  caption.padding_px = 20;
  list.items.push_back(caption);
  return list;
}

struct Fixture {
  Fixture()
      : compositor(options(true, false)),
        gpu_exporter(options(false, false)),
        exporter(options(false, true)),
        readback(kSize, YuvMatrix::kBt709, YuvRange::kLimited) {}
  static CompositorOptions options(bool rgba_output, bool blend_on_cpu) {
    context().makeCurrent();
    CompositorOptions o;
    o.width = kSize.width;
    o.height = kSize.height;
    o.rgba_output = rgba_output;
    o.blend_on_cpu = blend_on_cpu;
    return o;
  }
  Compositor compositor;
  Compositor gpu_exporter;  // I420 only, blended on the GPU
  Compositor exporter;      // I420 only, blended on the CPU, as `lapar render` uses it
  I420Readback readback;
  Frame background = makeI420(kSize, 0);
  Frame pip = makeI420({640, 360}, 1);
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_UploadBackground(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) {
    f.compositor.beginFrame(f.background);
    f.compositor.uploadBackground();
    glFinish();
  }
}
BENCHMARK(BM_UploadBackground)->Unit(benchmark::kMillisecond);

void BM_DrawPipAndCaption(benchmark::State& state) {
  Fixture& f = fixture();
  int64_t revision = 0;
  for (auto _ : state) {
    f.compositor.beginFrame(f.background);
    f.compositor.draw(pipAndCaption(f.pip, ++revision));
    glFinish();
  }
}
BENCHMARK(BM_DrawPipAndCaption)->Unit(benchmark::kMillisecond);

void BM_DrawCaptionOnly(benchmark::State& state) {
  Fixture& f = fixture();
  DrawList list = pipAndCaption(f.pip, 0);
  list.items.erase(list.items.begin(), list.items.begin() + 2);
  for (auto _ : state) {
    f.compositor.beginFrame(f.background);
    f.compositor.draw(list);
    glFinish();
  }
}
BENCHMARK(BM_DrawCaptionOnly)->Unit(benchmark::kMillisecond);

void BM_ComposeI420FastPath(benchmark::State& state) {
  Fixture& f = fixture();
  int64_t revision = 0;
  for (auto _ : state) {
    state.PauseTiming();
    f.compositor.beginFrame(f.background);
    f.compositor.uploadBackground();
    f.compositor.draw(pipAndCaption(f.pip, ++revision));
    glFinish();
    state.ResumeTiming();
    f.compositor.composeI420();
    glFinish();
  }
}
BENCHMARK(BM_ComposeI420FastPath)->Unit(benchmark::kMillisecond);

void BM_ComposeRgba(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) {
    state.PauseTiming();
    f.compositor.beginFrame(f.background);
    f.compositor.uploadBackground();
    glFinish();
    state.ResumeTiming();
    f.compositor.composeRgba();
    glFinish();
  }
}
BENCHMARK(BM_ComposeRgba)->Unit(benchmark::kMillisecond);

void BM_Readback(benchmark::State& state) {
  Fixture& f = fixture();
  f.compositor.beginFrame(f.background);
  f.compositor.composeI420();
  for (auto _ : state) {
    auto frame = f.readback.push(f.compositor, 0, 0);
    benchmark::DoNotOptimize(frame);
  }
}
BENCHMARK(BM_Readback)->Unit(benchmark::kMillisecond);

void BM_FullFrame(benchmark::State& state) {
  Fixture& f = fixture();
  int64_t revision = 0;
  for (auto _ : state) {
    f.compositor.beginFrame(f.background);
    f.compositor.uploadBackground();
    f.compositor.draw(pipAndCaption(f.pip, ++revision));
    f.compositor.composeI420();
    auto frame = f.readback.push(f.compositor, 0, 0);
    benchmark::DoNotOptimize(frame);
  }
}
BENCHMARK(BM_FullFrame)->Unit(benchmark::kMillisecond);

// What `lapar render` does per frame (no window): arg 1 blends the overlay on the CPU (the
// video never enters GL), arg 0 on the GPU (video quads go straight into the planes).
void BM_FullFrameExport(benchmark::State& state) {
  Fixture& f = fixture();
  Compositor& exporter = state.range(0) ? f.exporter : f.gpu_exporter;
  int64_t revision = 0;
  for (auto _ : state) {
    exporter.beginFrame(f.background);
    exporter.uploadBackground();
    exporter.draw(pipAndCaption(f.pip, ++revision));
    exporter.composeI420();
    auto frame = f.readback.push(exporter, 0, 0);
    benchmark::DoNotOptimize(frame);
  }
}
BENCHMARK(BM_FullFrameExport)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The CPU blend alone: a 640x360 patch, a quarter of it clear, over 1080p planes.
void BM_BlendOverlayIntoI420(benchmark::State& state) {
  Frame planes = makeI420(kSize, 2);
  cv::Mat rgba(360, 640, CV_8UC4);
  cv::randu(rgba, cv::Scalar::all(0), cv::Scalar::all(255));
  rgba(cv::Rect(0, 0, 320, 180)).setTo(cv::Scalar::all(0));
  const cv::Matx44f m = rgbToYuvMatrix(YuvMatrix::kBt709, YuvRange::kLimited);
  for (auto _ : state) {
    blendOverlayIntoI420(rgba, {1240, 40}, m, planes.yuv);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * rgba.total());
}
BENCHMARK(BM_BlendOverlayIntoI420)->Unit(benchmark::kMicrosecond);

// The export frame's parts: 0 = nothing drawn, 1 = the video quad alone, 2 = caption alone.
void BM_ExportParts(benchmark::State& state) {
  Fixture& f = fixture();
  int64_t revision = 0;
  for (auto _ : state) {
    DrawList list = pipAndCaption(f.pip, ++revision);
    if (state.range(0) == 0) list.items.clear();
    if (state.range(0) == 1) list.items.resize(1);
    if (state.range(0) == 2) list.items.erase(list.items.begin(), list.items.begin() + 2);
    f.exporter.beginFrame(f.background);
    f.exporter.uploadBackground();
    f.exporter.draw(list);
    f.exporter.composeI420();
    auto frame = f.readback.push(f.exporter, 0, 0);
    benchmark::DoNotOptimize(frame);
  }
}
BENCHMARK(BM_ExportParts)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace lapar
