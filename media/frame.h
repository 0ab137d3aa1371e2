#pragma once
// Frame: one picture with its timestamp, as it travels from a FrameSource through tracking and
// rendering to a FrameSink. Timestamps travel with the data: every output is stamped with the
// pts_us of the input it was made from.

#include <cstdint>
#include <memory>
#include <opencv2/core/mat.hpp>

namespace lapar {

struct Rational {
  int num = 0;
  int den = 1;
  double toDouble() const { return den == 0 ? 0.0 : static_cast<double>(num) / den; }
  bool valid() const { return num > 0 && den > 0; }
};

enum class YuvMatrix { kBt601, kBt709 };
enum class YuvRange { kLimited, kFull };

// 8-bit 4:2:0 planes (I420). The Mats may be views into decoder or readback memory; `owner`
// keeps that memory alive for as long as any copy of the planes exists.
struct YuvPlanes {
  cv::Mat y;  // CV_8UC1, width x height
  cv::Mat u;  // CV_8UC1, ceil(width/2) x ceil(height/2)
  cv::Mat v;  // CV_8UC1, same size as u
  YuvMatrix matrix = YuvMatrix::kBt709;
  YuvRange range = YuvRange::kLimited;
  std::shared_ptr<const void> owner;

  bool empty() const { return y.empty(); }
};

struct Frame {
  int64_t pts_us = 0;  // presentation time, microseconds from the stream start
  int64_t index = 0;   // 0-based position in its source
  cv::Mat image;       // CPU pixels: CV_8UC3 BGR or CV_8UC4 RGBA (the source's option says which); may be empty
  YuvPlanes yuv;       // decoded planes for the GPU path; may be empty

  int width() const { return !image.empty() ? image.cols : yuv.y.cols; }
  int height() const { return !image.empty() ? image.rows : yuv.y.rows; }
  bool empty() const { return image.empty() && yuv.empty(); }
};

// Default colour matrix of untagged video, as players do: BT.601 below 720 lines, else BT.709.
inline YuvMatrix defaultMatrixForHeight(int height) {
  return height < 720 ? YuvMatrix::kBt601 : YuvMatrix::kBt709;
}

}  // namespace lapar
