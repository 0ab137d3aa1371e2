// Cost of lapar's anchors on one core (cv::setNumThreads(1)): the pyramid shared per frame,
// one anchor's registration, and whole updates with 1 / 4 / 16 anchors at 720p and 1080p.
// Frames are a mosaic of Debian's opencv-doc pictures panned back and forth (grey, as the render
// path's Y plane), so tracking stays continuous while the benchmark loops.
//
// Per-anchor cost = (update with N anchors - shared pyramid - background motion) / N: both are
// measured once per frame whatever the number of anchors. Read the CPU column: the wall time
// includes waiting for a core on a shared machine.
#include <benchmark/benchmark.h>

#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tracking/anchor/anchor_acquisition.h"
#include "tracking/anchor/anchor_template.h"
#include "tracking/anchor/anchor_tracker.h"
#include "tracking/anchor/background_motion.h"
#include "tracking/anchor/frame_pyramid.h"

namespace lapar {
namespace {

constexpr int kFrames = 48;

struct Clip {
  std::vector<Frame> frames;  // ping-pong: frame k+1 continues frame k, the last the first
  cv::Mat reference;
  std::vector<AnchorSpec> anchors;
};

// Per pixel: how many corner-like pixels a disc of `radius` about it would hold (box approx.).
cv::Mat textureScore(const cv::Mat& grey, double radius) {
  cv::Mat eig, score;
  cv::cornerMinEigenVal(grey, eig, 3);
  cv::threshold(eig, eig, 0.002, 1.0, cv::THRESH_BINARY);
  const int k = static_cast<int>(2 * radius) | 1;
  cv::boxFilter(eig, score, -1, cv::Size(k, k));
  return score;
}

cv::Size sizeFor(int height) { return height == 720 ? cv::Size(1280, 720) : cv::Size(1920, 1080); }

const Clip& clip(int height, int anchors) {
  static std::map<std::pair<int, int>, Clip> clips;
  auto key = std::make_pair(height, anchors);
  auto it = clips.find(key);
  if (it != clips.end()) return it->second;
  // Four of opencv-doc's pictures in a 2x2 mosaic, each scaled up less than 2x: one picture
  // stretched over the whole frame leaves smooth, blurred patches that a tracker rightly drops.
  const cv::Size size = sizeFor(height);
  const cv::Size tile(size.width * 3 / 4, size.height * 3 / 4);
  cv::Mat texture(tile.height * 2, tile.width * 2, CV_8U);
  const char* names[] = {"graf1.png", "baboon.jpg", "building.jpg", "box_in_scene.png"};
  for (int i = 0; i < 4; ++i) {
    const cv::Mat picture = cv::imread(
        std::string("/usr/share/doc/opencv-doc/examples/data/") + names[i], cv::IMREAD_GRAYSCALE);
    if (picture.empty()) throw std::runtime_error(std::string("needs opencv-doc's ") + names[i]);
    cv::Mat part = texture(cv::Rect((i % 2) * tile.width, (i / 2) * tile.height, tile.width,
                                    tile.height));
    cv::resize(picture, part, tile, 0, 0, cv::INTER_CUBIC);
  }
  Clip c;
  for (int k = 0; k < kFrames; ++k) {
    // One sine period there and back: 20 px per frame at most at 1080p.
    const double phase = std::sin(2 * CV_PI * k / kFrames);
    const double dx = 0.08 * size.width * phase, dy = 0.05 * size.height * phase;
    const cv::Matx23d m(1, 0, -size.width / 4.0 - dx, 0, 1, -size.height / 4.0 - dy);
    Frame f;
    cv::warpAffine(texture, f.yuv.y, m, size, cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
    f.index = k;
    f.pts_us = k * 33333;
    c.frames.push_back(f);
  }
  c.reference = c.frames[0].yuv.y;
  // Anchors on a grid over the middle of the frame, each at its cell's most textured spot: a
  // smooth patch would be lost and the benchmark would time re-acquisition instead.
  const int cols = anchors >= 16 ? 4 : anchors >= 4 ? 2 : 1;
  const int rows = (anchors + cols - 1) / cols;
  const double radius = 60.0 * height / 1080.0;
  const cv::Mat texture_score = textureScore(c.reference, radius);
  for (int i = 0; i < anchors; ++i) {
    const cv::Rect2d cell(size.width * (0.2 + 0.6 * (i % cols) / cols),
                          size.height * (0.2 + 0.6 * (i / cols) / rows), 0.6 * size.width / cols,
                          0.6 * size.height / rows);
    cv::Point best;
    cv::minMaxLoc(texture_score(cv::Rect(cell)), nullptr, nullptr, nullptr, &best);
    const cv::Point2d centre(cell.x + best.x, cell.y + best.y);
    c.anchors.push_back({"a" + std::to_string(i), pointRegion(centre, radius)});
  }
  return clips.emplace(key, std::move(c)).first->second;
}

void BM_SharedPyramid(benchmark::State& state) {
  cv::setNumThreads(1);
  const Clip& c = clip(static_cast<int>(state.range(0)), 1);
  FramePyramid pyramid;
  int k = 0;
  for (auto _ : state) {
    pyramid.build(c.frames[k++ % kFrames], PyramidParams{});
    benchmark::DoNotOptimize(pyramid.image(0).data);
  }
}
BENCHMARK(BM_SharedPyramid)->Arg(720)->Arg(1080)->Unit(benchmark::kMillisecond);

// The camera's motion over the whole picture, measured once per frame for every anchor (its
// features kept from frame to frame, as in a tracker): the pyramids are built outside the timing.
void BM_BackgroundMotion(benchmark::State& state) {
  cv::setNumThreads(1);
  const Clip& c = clip(static_cast<int>(state.range(0)), 1);
  std::vector<FramePyramid> pyramids(kFrames);
  for (int k = 0; k < kFrames; ++k) pyramids[k].build(c.frames[k], PyramidParams{});
  BackgroundMotion motion;
  int k = 0, measured = 0, total = 0;
  for (auto _ : state) {
    measured += motion.estimate(pyramids[k % kFrames], pyramids[(k + 1) % kFrames]).has_value();
    ++k;
    ++total;
  }
  state.counters["measured"] = total ? double(measured) / total : 0.0;  // must stay 1
}
BENCHMARK(BM_BackgroundMotion)->Arg(720)->Arg(1080)->Unit(benchmark::kMillisecond);

// A whole update: shared pyramid + every anchor's flow, fit and registration.
void BM_TrackAnchors(benchmark::State& state, TrackerMethod method) {
  cv::setNumThreads(1);
  const int anchors = static_cast<int>(state.range(1));
  const Clip& c = clip(static_cast<int>(state.range(0)), anchors);
  auto tracker = createAnchorTracker(method);
  for (const auto& a : c.anchors) tracker->addAnchor(a, c.reference);
  int k = 0, good = 0, total = 0;
  for (auto _ : state) {
    for (const auto& s : tracker->update(c.frames[k++ % kFrames])) good += hasPose(s.status);
    total += anchors;
  }
  state.counters["tracking"] = total ? double(good) / total : 0.0;  // must stay 1
}
BENCHMARK_CAPTURE(BM_TrackAnchors, lapar, TrackerMethod::kLapar)
    ->ArgsProduct({{720, 1080}, {1, 4, 16}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrackAnchors, thesis, TrackerMethod::kThesis)
    ->ArgsProduct({{1080}, {4}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrackAnchors, csrt, TrackerMethod::kCsrt)
    ->ArgsProduct({{1080}, {4}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrackAnchors, kcf, TrackerMethod::kKcf)
    ->ArgsProduct({{1080}, {4}})
    ->Unit(benchmark::kMillisecond);

// One anchor's registration against its template (the drift correction and check).
void BM_Registration(benchmark::State& state) {
  cv::setNumThreads(1);
  const Clip& c = clip(static_cast<int>(state.range(0)), 1);
  const AnchorTemplate templ(c.anchors[0], c.reference, TemplateParams{});
  FramePyramid pyramid;
  pyramid.build(c.frames[0], PyramidParams{});
  for (auto _ : state) benchmark::DoNotOptimize(templ.registerTo(pyramid, cv::Matx33d::eye()));
}
BENCHMARK(BM_Registration)->Arg(720)->Arg(1080)->Unit(benchmark::kMillisecond);

// Looking for lost anchors: ORB over the frame (once per frame) and matching one anchor.
void BM_FrameKeypoints(benchmark::State& state) {
  cv::setNumThreads(1);
  const Clip& c = clip(static_cast<int>(state.range(0)), 1);
  FramePyramid pyramid;
  pyramid.build(c.frames[5], PyramidParams{});
  const LaparTrackerParams p;
  for (auto _ : state)
    benchmark::DoNotOptimize(
        detectFrameKeypoints(pyramid, p.acquire_features, p.acquire_max_side_px));
}
BENCHMARK(BM_FrameKeypoints)->Arg(720)->Arg(1080)->Unit(benchmark::kMillisecond);

void BM_MatchAnchor(benchmark::State& state) {
  cv::setNumThreads(1);
  const Clip& c = clip(static_cast<int>(state.range(0)), 1);
  const AnchorTemplate templ(c.anchors[0], c.reference, TemplateParams{});
  FramePyramid pyramid;
  pyramid.build(c.frames[5], PyramidParams{});
  const LaparTrackerParams p;
  const FrameKeypoints keypoints =
      detectFrameKeypoints(pyramid, p.acquire_features, p.acquire_max_side_px);
  for (auto _ : state) benchmark::DoNotOptimize(matchAnchor(templ, keypoints));
}
BENCHMARK(BM_MatchAnchor)->Arg(720)->Arg(1080)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace lapar
