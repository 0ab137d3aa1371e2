#include "tracking/anchor/frame_pyramid.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "media/error.h"

namespace lapar {

cv::Mat greyImage(const cv::Mat& image) {
  if (image.empty()) return {};
  if (image.depth() != CV_8U) throw Error("anchor tracking needs 8-bit images");
  cv::Mat grey;
  switch (image.channels()) {
    case 1: return image;
    case 3: cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY); return grey;
    case 4: cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY); return grey;
    default: throw Error("anchor tracking: unsupported image with " +
                         std::to_string(image.channels()) + " channels");
  }
}

cv::Mat greyImage(const Frame& frame) {
  if (!frame.yuv.empty()) return frame.yuv.y;
  if (frame.image.empty()) throw Error("anchor tracking: frame " + std::to_string(frame.index) +
                                       " has neither an image nor YUV planes");
  return greyImage(frame.image);
}

void FramePyramid::build(const Frame& frame, const PyramidParams& params) {
  build(greyImage(frame), frame.pts_us, frame.index, params);
}

void FramePyramid::build(const cv::Mat& grey, int64_t pts_us, int64_t index,
                         const PyramidParams& params) {
  CV_Assert(grey.type() == CV_8UC1);
  params_ = params;
  pts_us_ = pts_us;
  index_ = index;
  // Derivatives once per frame: LK would otherwise compute them over whole levels per call.
  // Level 0 is always copied: the grey image may be a decoder's buffer, recycled after this
  // frame, while the pyramid lives on as the next frame's "previous".
  cv::buildOpticalFlowPyramid(grey, levels_, params.window, params.max_level, true,
                              cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, false);
}

}  // namespace lapar
