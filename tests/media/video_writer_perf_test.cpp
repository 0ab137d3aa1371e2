// Rough cost of VideoWriter::write with I420 input at 1080p (the export hot path). Disabled by
// default (slow, machine dependent); run with
//   lapar_media_tests --gtest_also_run_disabled_tests --gtest_filter='*Perf*'

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <opencv2/core.hpp>

#include "media/video_writer.h"
#include "tests/media/media_fixtures.h"

namespace lapar {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

std::vector<Frame> frames1080p(int count) {
  std::vector<Frame> frames;
  for (int i = 0; i < count; ++i) {
    frames.push_back(test::patternFrame(i, test::ptsForIndex(i, {30, 1}), true, 1920, 1080));
  }
  return frames;
}

TEST(VideoWriterPerf, DISABLED_Yuv1080pWriteCost) {
  const auto dir = test::scratchDir("perf_1080p");
  const auto frames = frames1080p(60);

  // What write() adds before the encoder: three plane copies into an AVFrame-like buffer.
  std::vector<uint8_t> target(static_cast<size_t>(1984) * 1080 * 3 / 2);
  auto start = Clock::now();
  for (const Frame& f : frames) {
    uint8_t* dst = target.data();
    for (const cv::Mat* plane : {&f.yuv.y, &f.yuv.u, &f.yuv.v}) {
      const int stride = plane == &f.yuv.y ? 1984 : 992;
      for (int row = 0; row < plane->rows; ++row)
        std::memcpy(dst + row * stride, plane->ptr(row), plane->cols);
      dst += static_cast<size_t>(stride) * plane->rows;
    }
  }
  std::printf("plane copy only:        %6.2f ms/frame\n", msSince(start) / frames.size());

  struct Case {
    const char* name;
    VideoCodec codec;
    const char* preset;
    const char* file;
  };
  for (const Case c : {Case{"x264 medium", VideoCodec::kH264, "medium", "medium.mp4"},
                       Case{"x264 veryfast", VideoCodec::kH264, "veryfast", "veryfast.mp4"},
                       Case{"x264 ultrafast", VideoCodec::kH264, "ultrafast", "ultrafast.mp4"},
                       Case{"ffv1", VideoCodec::kFfv1, "medium", "lossless.mkv"}}) {
    auto writer = VideoWriter::open(
        dir / c.file, {.width = 1920, .height = 1080, .codec = c.codec, .preset = c.preset});
    start = Clock::now();
    for (const Frame& f : frames) writer->write(f);
    const double write_ms = msSince(start);
    const auto close_start = Clock::now();
    writer->close();
    std::printf("%-22s  %6.2f ms/frame in write(), %6.2f ms/frame including close()\n", c.name,
                write_ms / frames.size(), (write_ms + msSince(close_start)) / frames.size());
  }
}

}  // namespace
}  // namespace lapar
