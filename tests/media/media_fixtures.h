#pragma once
// Shared by the media tests: frames whose pixels encode their own index (a smooth moving
// texture plus a 16-bit bar code), writing and reading whole videos, PSNR, damaging files,
// and running the ffmpeg command-line tools to produce or check fixtures.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "media/ffmpeg/video_writer.h"
#include "media/frame.h"
#include "media/frame_source.h"
#include "tests/support/test_support.h"

namespace lapar::test {

constexpr int kWidth = 320;
constexpr int kHeight = 240;

// BGR8 picture for frame `index`: moving gradients, a moving square and the index's bar code.
cv::Mat patternImage(int64_t index, int width = kWidth, int height = kHeight);
// The bar code in a BGR image or a luma plane; -1 when it cannot be read.
int64_t readBarcode(const cv::Mat& image);

// OpenCV's I420 of a BGR image, as lapar::YuvPlanes (views kept alive by owner).
YuvPlanes toPlanes(const cv::Mat& bgr);
// patternImage(index) as a frame: as planes (yuv) or as a BGR image.
Frame patternFrame(int64_t index, int64_t pts_us, bool as_yuv, int width = kWidth,
                   int height = kHeight);
int64_t ptsForIndex(int64_t index, Rational rate);

// Writes `count` pattern frames at options.frame_rate and closes the file.
void writePatternVideo(const std::filesystem::path& path, WriterOptions options, int count,
                       bool as_yuv = true);
std::vector<Frame> readAll(const std::filesystem::path& path, const SourceOptions& options = {});

double psnr(const cv::Mat& a, const cv::Mat& b);
// Overwrites `count` bytes at `offset` with a fixed garbage pattern.
void overwriteBytes(const std::filesystem::path& path, int64_t offset, int64_t count);
void truncateTo(const std::filesystem::path& source, const std::filesystem::path& target,
                int64_t size);

// Runs ffmpeg / ffprobe (Debian's, from the ffmpeg package) quietly; returns their output.
CommandResult runFfmpeg(const std::vector<std::string>& args);
CommandResult runFfprobe(const std::vector<std::string>& args);

}  // namespace lapar::test
