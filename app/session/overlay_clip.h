#pragma once
// OverlayClip: a picture-in-picture source for `lapar render --overlay` and lessons' clips: a
// still image, or a video clip decoded on its own thread and looped on the output's clock (clip
// time = output time modulo the clip's duration), so it never stalls the export. A clip may
// start at start_us (and loop back there), or play once and hold its last frame.

#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "lesson/draw/draw_list.h"
#include "media/bounded_queue.h"
#include "media/frame_source.h"

namespace lapar {

struct ClipPlayback {
  int64_t start_us = 0;  // where in the clip playing starts (and loops back to)
  bool loop = true;      // false: hold the last frame
};

class OverlayClip {
 public:
  // Opens an image (PNG, JPEG, ...; alpha kept) or any video FFmpeg reads. Throws lapar::Error.
  static std::unique_ptr<OverlayClip> open(const std::string& path,
                                           const ClipPlayback& playback = {});
  ~OverlayClip();

  // The picture to show at output time t_us (from the start of the output; with a start_us,
  // t_us = start_us shows the first frame). For a clip, frames must be asked for in increasing
  // time.
  const ImageSource& at(int64_t t_us);
  cv::Size size() const { return size_; }
  bool isVideo() const { return reader_ != nullptr; }

 private:
  OverlayClip() = default;
  void decodeLoop();

  std::string path_;
  ClipPlayback playback_;
  cv::Size size_;
  ImageSource current_;
  std::unique_ptr<FrameSource> reader_;
  int64_t loop_duration_us_ = 0;
  std::unique_ptr<BoundedQueue<Frame>> queue_;
  std::optional<Frame> next_;
  std::thread thread_;
  std::exception_ptr error_;
};

}  // namespace lapar
