#pragma once
// AuthorVideo: the video under `lapar author`: a file (play, pause, step, scrub by seeking) or a
// live camera (play and pause only), and the lesson's anchors tracked live on it.
//
// Scrubbing a file seeks: VideoReader::seek goes back to the keyframe at or before the target
// and decodes forward to it, so a scrub costs up to one GOP of decoding (x264's default: 250
// frames; lapar's own recordings are shorter). Playing decodes in order on the UI thread and
// paces itself to the file's timestamps; a slow machine plays slower, never skips.
// Does NOT draw.

#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "lesson/format/lesson.h"
#include "media/frame_source.h"
#include "tracking/anchor/anchor_tracker.h"
#include "tracking/scene_state.h"

namespace lapar {

class VideoReader;

class AuthorVideo {
 public:
  // A file path or a V4L2 device. Throws lapar::Error when it cannot be opened or shows no frame.
  explicit AuthorVideo(const std::string& spec, bool camera);
  ~AuthorVideo();

  // Advances while playing (at the file's pace); true when the frame changed.
  bool tick();
  void play(bool on);
  bool playing() const { return playing_; }
  bool live() const { return reader_ == nullptr; }
  // Files only: the frame at or after t_us (paused); the next / previous frame.
  void seek(int64_t t_us);
  void step(int frames);

  const Frame& frame() const { return frame_; }
  cv::Size size() const { return {frame_.width(), frame_.height()}; }
  int64_t durationUs() const { return duration_us_; }
  int64_t frameIntervalUs() const { return interval_us_; }
  // Bumped when the picture changes: trackers use it to know when the video jumped.
  int64_t seeks() const { return seeks_; }

 private:
  bool readNext();

  std::unique_ptr<VideoReader> reader_;
  std::unique_ptr<FrameSource> camera_;
  Frame frame_;
  bool playing_ = false;
  int64_t duration_us_ = 0, interval_us_ = 33'333, seeks_ = 0;
  std::chrono::steady_clock::time_point started_;
  int64_t started_pts_us_ = 0;
};

// The lesson's anchors followed through the video from its reference image. Rebuilt when the
// anchors or the reference change, and when the video jumps (the tracker then re-acquires).
class AuthorTracking {
 public:
  // The scene for the current frame; anchors that cannot be tracked are left out (the editor
  // shows them as lost). `anchors_key` changes whenever the anchors or the reference do.
  const SceneState& update(const Lesson& lesson, const std::string& anchors_key,
                           const AuthorVideo& video);
  const SceneState& scene() const { return scene_; }
  // Why an anchor could not be added to the tracker ("" for none).
  const std::string& problem() const { return problem_; }

 private:
  void rebuild(const Lesson& lesson);

  std::unique_ptr<AnchorTracker> tracker_;
  std::string key_;
  int64_t seeks_ = -1, frame_index_ = -1, frame_pts_ = -1;
  SceneState scene_;
  std::string problem_;
};

}  // namespace lapar
