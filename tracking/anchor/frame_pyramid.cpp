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
  // Level 0 is always copied: the grey image may be a decoder's buffer, recycled after this
  // frame, while the pyramid lives on as the next frame's "previous".
  cv::buildOpticalFlowPyramid(grey, images_, params.window, params.max_level, false,
                              cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, false);
  derivative_ready_.assign(images_.size(), false);
}

std::vector<cv::Mat> FramePyramid::levels(int from) const {
  CV_Assert(from >= 0 && from < levelCount());
  // Derivatives once per frame and level: LK would otherwise compute them over whole levels per
  // call. Each level's come from a one-level "pyramid" of its image (reused, not copied).
  if (derivatives_.size() != images_.size()) derivatives_.assign(images_.size(), cv::Mat());
  std::vector<cv::Mat> out;
  std::vector<cv::Mat> one;
  for (int l = from; l < levelCount(); ++l) {
    if (!derivative_ready_[l]) {
      one.clear();
      cv::buildOpticalFlowPyramid(images_[l], one, params_.window, 0, true,
                                  cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, true);
      derivatives_[l] = one[1];
      derivative_ready_[l] = true;
    }
    out.push_back(images_[l]);
    out.push_back(derivatives_[l]);
  }
  return out;
}

}  // namespace lapar
