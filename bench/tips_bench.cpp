// Cost of the tip detectors' working frame on one core (cv::setNumThreads(1)): the frame
// averaged down to the shaft detector's 320 px as one OpenCV INTER_AREA resize (the peer) and
// as lapar's areaDownscale (halvings, then one resize for the rest), at 720p and 1080p.
// Read the CPU column: the wall time includes waiting for a core on a shared machine.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "tracking/tools/tool_geometry.h"

namespace lapar {
namespace {

cv::Mat frameOfHeight(int height) {
  cv::Mat bgr(cv::Size(height * 16 / 9, height), CV_8UC3);
  cv::randu(bgr, cv::Scalar::all(0), cv::Scalar::all(255));
  cv::GaussianBlur(bgr, bgr, cv::Size(5, 5), 2);
  return bgr;
}

void BM_WorkingFrameOneResize(benchmark::State& state) {
  cv::setNumThreads(1);
  const cv::Mat bgr = frameOfHeight(static_cast<int>(state.range(0)));
  const double scale = 320.0 / bgr.cols;
  cv::Mat out;
  for (auto _ : state) cv::resize(bgr, out, cv::Size(), scale, scale, cv::INTER_AREA);
}
BENCHMARK(BM_WorkingFrameOneResize)->Arg(720)->Arg(1080)->Unit(benchmark::kMillisecond);

void BM_WorkingFrameAreaDownscale(benchmark::State& state) {
  cv::setNumThreads(1);
  const cv::Mat bgr = frameOfHeight(static_cast<int>(state.range(0)));
  const double scale = 320.0 / bgr.cols;
  cv::Mat out;
  for (auto _ : state) areaDownscale(bgr, out, scale);
}
BENCHMARK(BM_WorkingFrameAreaDownscale)->Arg(720)->Arg(1080)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace lapar
