#include "tests/media/media_fixtures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "media/ffmpeg/video_reader.h"
#include "media/media_log.h"

namespace lapar::test {

namespace {

constexpr int kBits = 16;
constexpr int kCell = 16;      // bar-code cell size in pixels
constexpr int kBarcodeX = 32;  // left edge of bit 0

// Keeps FFmpeg's own chatter (x264 statistics, concealment notes) out of the test log.
const bool kQuietFfmpeg = [] {
  setMediaLogLevel(MediaLogLevel::kQuiet);
  return true;
}();

}  // namespace

cv::Mat patternImage(int64_t index, int width, int height) {
  const double t = static_cast<double>(index);
  cv::Mat image(height, width, CV_8UC3);
  std::vector<double> wave_x(width), wave_y(height), wave_xy(width + height);
  for (int x = 0; x < width; ++x) wave_x[x] = 128 + 60 * std::sin(x / 23.0 + t / 5.0);
  for (int y = 0; y < height; ++y) wave_y[y] = 128 + 60 * std::sin(y / 17.0 - t / 7.0);
  for (int s = 0; s < width + height; ++s) wave_xy[s] = 128 + 50 * std::sin(s / 31.0 + t / 3.0);
  for (int y = 0; y < height; ++y) {
    auto* row = image.ptr<cv::Vec3b>(y);
    for (int x = 0; x < width; ++x) {
      row[x] = cv::Vec3b(cv::saturate_cast<uchar>(wave_x[x]), cv::saturate_cast<uchar>(wave_y[y]),
                         cv::saturate_cast<uchar>(wave_xy[x + y]));
    }
  }
  const int square_x = static_cast<int>(index * 3 % (width - 40));
  cv::rectangle(image, cv::Rect(square_x, height / 2, 32, 32), cv::Scalar(40, 200, 230),
                cv::FILLED);
  for (int bit = 0; bit < kBits; ++bit) {
    const bool on = ((index >> bit) & 1) != 0;
    cv::rectangle(image, cv::Rect(kBarcodeX + bit * kCell, 0, kCell, kCell),
                  on ? cv::Scalar(255, 255, 255) : cv::Scalar(0, 0, 0), cv::FILLED);
  }
  return image;
}

int64_t readBarcode(const cv::Mat& image) {
  if (image.cols < kBarcodeX + kBits * kCell || image.rows < kCell) return -1;
  cv::Mat gray = image;
  if (image.channels() == 3) cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  if (image.channels() == 4) cv::cvtColor(image, gray, cv::COLOR_RGBA2GRAY);
  int64_t value = 0;
  for (int bit = 0; bit < kBits; ++bit) {
    const cv::Rect inner(kBarcodeX + bit * kCell + 4, 4, kCell - 8, kCell - 8);
    const double mean = cv::mean(gray(inner))[0];
    if (mean > 80 && mean < 170) return -1;  // neither black nor white: not a bar code
    if (mean >= 170) value |= int64_t{1} << bit;
  }
  return value;
}

YuvPlanes toPlanes(const cv::Mat& bgr) {
  auto i420 = std::make_shared<cv::Mat>();
  cv::cvtColor(bgr, *i420, cv::COLOR_BGR2YUV_I420);
  const int w = bgr.cols;
  const int h = bgr.rows;
  YuvPlanes planes;
  planes.y = (*i420)(cv::Rect(0, 0, w, h));
  planes.u = cv::Mat(h / 2, w / 2, CV_8UC1, i420->data + w * h);
  planes.v = cv::Mat(h / 2, w / 2, CV_8UC1, i420->data + w * h + (w / 2) * (h / 2));
  planes.matrix = YuvMatrix::kBt601;
  planes.range = YuvRange::kLimited;
  planes.owner = i420;
  return planes;
}

Frame patternFrame(int64_t index, int64_t pts_us, bool as_yuv, int width, int height) {
  Frame frame;
  frame.index = index;
  frame.pts_us = pts_us;
  const cv::Mat image = patternImage(index, width, height);
  if (as_yuv) {
    frame.yuv = toPlanes(image);
  } else {
    frame.image = image;
  }
  return frame;
}

int64_t ptsForIndex(int64_t index, Rational rate) {
  return (index * 1000000 * rate.den + rate.num / 2) / rate.num;
}

void writePatternVideo(const std::filesystem::path& path, WriterOptions options, int count,
                       bool as_yuv) {
  if (options.width == 0) options.width = kWidth;
  if (options.height == 0) options.height = kHeight;
  auto writer = VideoWriter::open(path, options);
  for (int i = 0; i < count; ++i) {
    writer->write(
        patternFrame(i, ptsForIndex(i, options.frame_rate), as_yuv, options.width, options.height));
  }
  writer->close();
}

std::vector<Frame> readAll(const std::filesystem::path& path, const SourceOptions& options) {
  auto reader = VideoReader::open(path, options);
  std::vector<Frame> frames;
  while (auto frame = reader->read()) frames.push_back(std::move(*frame));
  return frames;
}

double psnr(const cv::Mat& a, const cv::Mat& b) { return cv::PSNR(a, b); }

void overwriteBytes(const std::filesystem::path& path, int64_t offset, int64_t count) {
  std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
  ASSERT_TRUE(file.good()) << path;
  file.seekp(offset);
  for (int64_t i = 0; i < count; ++i) file.put(static_cast<char>((i * 37 + 11) & 0xff));
}

void truncateTo(const std::filesystem::path& source, const std::filesystem::path& target,
                int64_t size) {
  std::filesystem::copy_file(source, target, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::resize_file(target, static_cast<uintmax_t>(size));
}

CommandResult runFfmpeg(const std::vector<std::string>& args) {
  std::vector<std::string> argv{"ffmpeg", "-nostdin", "-hide_banner", "-loglevel", "error", "-y"};
  argv.insert(argv.end(), args.begin(), args.end());
  return runCommand(argv, 60);
}

CommandResult runFfprobe(const std::vector<std::string>& args) {
  std::vector<std::string> argv{"ffprobe", "-hide_banner", "-loglevel", "error"};
  argv.insert(argv.end(), args.begin(), args.end());
  return runCommand(argv, 60);
}

}  // namespace lapar::test
