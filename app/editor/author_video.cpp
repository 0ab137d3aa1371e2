#include "app/editor/author_video.h"

#include <thread>

#include "media/error.h"
#include "media/ffmpeg/image_io.h"
#include "media/ffmpeg/video_reader.h"

namespace lapar {
namespace {

SourceOptions options() {
  SourceOptions o;
  o.want_image = true;  // the trackers and the compositor both take the BGR image
  o.threads = 2;
  return o;
}

}  // namespace

AuthorVideo::AuthorVideo(const std::string& spec, bool camera) {
  if (camera) {
    camera_ = openFrameSource(spec, options());
  } else {
    reader_ = VideoReader::open(spec, options());
    duration_us_ = std::max<int64_t>(reader_->info().duration_us, 0);
  }
  const StreamInfo& info = camera ? camera_->info() : reader_->info();
  if (info.frame_rate.valid()) interval_us_ = static_cast<int64_t>(1e6 / info.frame_rate.toDouble());
  if (!readNext()) throw Error(spec + ": no frame could be read");
}

AuthorVideo::~AuthorVideo() = default;

bool AuthorVideo::readNext() {
  auto next = reader_ ? reader_->read() : camera_->read();
  if (!next) return false;
  frame_ = std::move(*next);
  if (!reader_) return true;
  duration_us_ = std::max(duration_us_, frame_.pts_us + interval_us_);
  return true;
}

void AuthorVideo::play(bool on) {
  if (on && reader_ && frame_.pts_us + interval_us_ >= duration_us_) seek(0);  // from the start
  playing_ = on;
  started_ = std::chrono::steady_clock::now();
  started_pts_us_ = frame_.pts_us;
}

bool AuthorVideo::tick() {
  if (!playing_) return false;
  if (!reader_) return readNext();  // a camera: its own pace
  const auto elapsed = std::chrono::duration_cast<std::chrono::microseconds>(
                           std::chrono::steady_clock::now() - started_)
                           .count();
  if (frame_.pts_us + interval_us_ > started_pts_us_ + elapsed) return false;
  if (!readNext()) {
    playing_ = false;  // the end: stay on the last frame
    return false;
  }
  return true;
}

void AuthorVideo::seek(int64_t t_us) {
  if (!reader_) return;
  t_us = std::clamp<int64_t>(t_us, 0, std::max<int64_t>(duration_us_ - 1, 0));
  reader_->seek(t_us);
  const Frame before = frame_;
  if (!readNext()) {  // past the last frame: the last one
    reader_->seek(std::max<int64_t>(duration_us_ - interval_us_, 0));
    if (!readNext()) {
      reader_->seek(before.pts_us);
      if (!readNext()) frame_ = before;
    }
  }
  ++seeks_;
  started_ = std::chrono::steady_clock::now();
  started_pts_us_ = frame_.pts_us;
}

void AuthorVideo::step(int frames) {
  if (!reader_) return;
  if (frames == 1) {
    if (readNext()) started_pts_us_ = frame_.pts_us;  // in order: the trackers keep going
    return;
  }
  seek(frame_.pts_us + frames * interval_us_);
}

// ---- tracking ----

void AuthorTracking::rebuild(const Lesson& lesson) {
  tracker_ = createAnchorTracker(TrackerMethod::kLapar);
  problem_.clear();
  scene_ = {};
  if (lesson.anchors.empty()) return;
  cv::Mat reference;
  try {
    reference = readImage(lesson.reference_image.path);
  } catch (const Error& e) {
    problem_ = e.what();
    return;
  }
  for (const AnchorSpec& a : lesson.anchors) {
    try {
      tracker_->addAnchor(a, reference);
    } catch (const Error& e) {
      problem_ = "anchor \"" + a.id + "\": " + e.what();
    }
  }
}

const SceneState& AuthorTracking::update(const Lesson& lesson, const std::string& anchors_key,
                                         const AuthorVideo& video) {
  const Frame& f = video.frame();
  if (!tracker_ || anchors_key != key_ || video.seeks() != seeks_) {
    key_ = anchors_key;
    seeks_ = video.seeks();
    rebuild(lesson);
    frame_pts_ = -1;
  }
  if (f.pts_us == frame_pts_) return scene_;
  frame_pts_ = f.pts_us;
  scene_.pts_us = f.pts_us;
  scene_.frame_index = f.index;
  scene_.anchors = tracker_->update(f);
  return scene_;
}

}  // namespace lapar
