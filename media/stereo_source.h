#pragma once
// StereoSource: left/right frame pairs from a stereo recording, either one side-by-side video
// (like SurgT's 2560x1024 = two 1280x1024 views, left view on the left) or two streams (two
// files, cameras or image sequences) read in step. Built on FrameSource.
//
// Expected usage:
//   auto stereo = StereoSource::openSideBySide("stereo.mp4");
//   while (auto pair = stereo->read()) track(pair->left, pair->right);
//
// The halves are views into the decoded frame (no copy). Two streams are paired by position,
// not by timestamp: the pair carries the left stream's pts_us. It does NOT rectify
// (tracking/stereo/stereo.h does).

#include <memory>
#include <optional>
#include <string>

#include "media/frame_source.h"

namespace lapar {

struct StereoFrame {
  Frame left, right;
};

class StereoSource {
 public:
  // Throws lapar::Error when the video cannot be opened or its width is odd.
  static std::unique_ptr<StereoSource> openSideBySide(const std::string& spec,
                                                      const SourceOptions& options = {});
  // Throws lapar::Error when either cannot be opened or their sizes differ.
  static std::unique_ptr<StereoSource> openPair(const std::string& left_spec,
                                                const std::string& right_spec,
                                                const SourceOptions& options = {});
  // Wraps sources already open (side_by_side: `left` only, right must be null).
  StereoSource(std::unique_ptr<FrameSource> left, std::unique_ptr<FrameSource> right);

  // Next pair, or nullopt when either stream ends. Throws lapar::Error.
  std::optional<StereoFrame> read();
  // One view's size (half the width of a side-by-side video).
  int width() const { return width_; }
  int height() const { return height_; }
  bool sideBySide() const { return right_ == nullptr; }
  const StreamInfo& leftInfo() const { return left_->info(); }

 private:
  std::unique_ptr<FrameSource> left_, right_;
  int width_ = 0, height_ = 0;
};

// The left and right halves of a side-by-side frame (image and I420 planes), sharing its pixels.
// Throws lapar::Error when the width is odd (or not a multiple of 4 with planes).
StereoFrame splitSideBySide(const Frame& frame);

}  // namespace lapar
