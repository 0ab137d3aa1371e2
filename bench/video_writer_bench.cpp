// Cost of VideoWriter::write with I420 input at 1080p, the export hot path, per codec and
// preset (what `lapar render` pays in its encode thread). Frames are a moving gradient with
// noise so the encoder has real work; the file goes to $TMPDIR.
//   ./build/bench/video_writer_bench
#include <benchmark/benchmark.h>

#include <filesystem>
#include <opencv2/core.hpp>

#include "media/ffmpeg/video_writer.h"

namespace lapar {
namespace {

constexpr int kWidth = 1920;
constexpr int kHeight = 1080;
constexpr int kFrames = 30;

Frame movingFrame(int index) {
  Frame f;
  f.index = index;
  f.pts_us = index * 1'000'000LL / 30;
  f.yuv.y.create(kHeight, kWidth, CV_8UC1);
  for (int r = 0; r < kHeight; ++r) {
    uint8_t* row = f.yuv.y.ptr(r);
    for (int c = 0; c < kWidth; ++c) row[c] = static_cast<uint8_t>((c + r + 8 * index) & 0xff);
  }
  cv::Mat noise(kHeight, kWidth, CV_8UC1);
  cv::randu(noise, 0, 24);
  f.yuv.y += noise;
  f.yuv.u = cv::Mat(kHeight / 2, kWidth / 2, CV_8UC1, cv::Scalar(110 + index % 20));
  f.yuv.v = cv::Mat(kHeight / 2, kWidth / 2, CV_8UC1, cv::Scalar(140));
  return f;
}

void BM_WriteI420(benchmark::State& state, VideoCodec codec, const char* preset,
                  const char* file) {
  std::vector<Frame> frames;
  for (int i = 0; i < kFrames; ++i) frames.push_back(movingFrame(i));
  const auto path = std::filesystem::temp_directory_path() / file;
  for (auto _ : state) {
    auto writer = VideoWriter::open(
        path, {.width = kWidth, .height = kHeight, .codec = codec, .preset = preset});
    for (const Frame& f : frames) writer->write(f);
    writer->close();  // flushing the encoder's look-ahead is part of the cost
  }
  state.SetItemsProcessed(static_cast<int64_t>(kFrames) * state.iterations());  // frames/s
  std::filesystem::remove(path);
}

BENCHMARK_CAPTURE(BM_WriteI420, x264_medium, VideoCodec::kH264, "medium", "lapar_w_medium.mp4")
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_WriteI420, x264_veryfast, VideoCodec::kH264, "veryfast", "lapar_w_vf.mp4")
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_WriteI420, x264_ultrafast, VideoCodec::kH264, "ultrafast", "lapar_w_uf.mp4")
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_WriteI420, ffv1, VideoCodec::kFfv1, "medium", "lapar_w_ffv1.mkv")
    ->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace lapar
