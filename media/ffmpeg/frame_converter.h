#pragma once
// Private to media/: turns a decoded AVFrame into lapar::Frame pixels: a BGR8 or RGBA8 image
// (libswscale) and/or I420 planes, both rotated clockwise by 0/90/180/270 degrees.
// I420 planes are zero-copy views into the decoder's frame when it already is 8-bit 4:2:0
// (yuv420p / yuvj420p), unrotated, with positive strides; YuvPlanes::owner then holds a
// reference to that frame. Any other format is converted (and owner stays empty: the Mats own
// their memory).

#include "media/ffmpeg/ffmpeg_util.h"
#include "media/frame.h"
#include "media/frame_source.h"

namespace lapar {

class FrameConverter {
 public:
  // `matrix` / `range` describe the decoded YUV (and tag the I420 planes handed out).
  FrameConverter(const SourceOptions& options, int rotation_cw, YuvMatrix matrix, YuvRange range);

  // Fills out.image and/or out.yuv as the options ask.
  void convert(const AVFrame& decoded, Frame& out);

 private:
  cv::Mat toImage(const AVFrame& decoded);
  YuvPlanes toYuv(const AVFrame& decoded);
  cv::Mat rotated(const cv::Mat& image) const;

  SourceOptions options_;
  int rotation_cw_;
  YuvMatrix matrix_;
  YuvRange range_;
  ff::Scaler image_scaler_;
  ff::Scaler yuv_scaler_;
};

}  // namespace lapar
