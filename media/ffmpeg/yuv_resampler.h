#pragma once
// YuvResampler: a frame's I420 planes at a smaller size (libswscale), and as BGR (with the
// planes' own matrix and range), for the trackers that run below the video's resolution. Keeps
// its swscale contexts between frames.
//
//   YuvResampler resample;
//   resample.resample(frame.yuv, {1280, 720});
//   cv::Mat grey = resample.planes().y, bgr = resample.bgr();

#include <memory>
#include <opencv2/core/mat.hpp>

#include "media/frame.h"

namespace lapar {

class YuvResampler {
 public:
  YuvResampler();
  ~YuvResampler();
  YuvResampler(YuvResampler&&) noexcept;
  YuvResampler& operator=(YuvResampler&&) noexcept;

  // Scales the planes (into new buffers: what planes() handed out before stays valid).
  void resample(const YuvPlanes& yuv, cv::Size size);
  const YuvPlanes& planes() const;  // the last resample()'s
  cv::Mat bgr();                    // of the last resample(): CV_8UC3, full range

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lapar
