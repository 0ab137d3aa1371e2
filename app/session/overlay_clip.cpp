#include "app/session/overlay_clip.h"

#include <filesystem>

#include "media/error.h"
#include "media/ffmpeg/image_io.h"
#include "media/ffmpeg/video_reader.h"

namespace lapar {
namespace {

bool looksLikeImage(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".webp" ||
         ext == ".tif" || ext == ".tiff";
}

}  // namespace

std::unique_ptr<OverlayClip> OverlayClip::open(const std::string& path,
                                               const ClipPlayback& playback) {
  std::unique_ptr<OverlayClip> clip(new OverlayClip());
  clip->path_ = path;
  clip->playback_ = playback;
  clip->current_.key = "overlay:" + path;
  if (looksLikeImage(path)) {
    clip->current_.rgba = readImage(path, PixelFormat::kRgba8);
    clip->current_.revision = 1;
    clip->size_ = clip->current_.rgba.size();
    return clip;
  }
  SourceOptions options;
  options.want_image = false;
  options.want_yuv = true;
  clip->reader_ = VideoReader::open(path, options);
  const StreamInfo& info = clip->reader_->info();
  clip->size_ = {info.width, info.height};
  if (playback.start_us > 0)
    static_cast<VideoReader*>(clip->reader_.get())->seek(playback.start_us);
  clip->queue_ = std::make_unique<BoundedQueue<Frame>>(3);
  clip->thread_ = std::thread([c = clip.get()] { c->decodeLoop(); });
  return clip;
}

OverlayClip::~OverlayClip() {
  if (queue_) queue_->close();
  if (thread_.joinable()) thread_.join();
}

void OverlayClip::decodeLoop() {
  try {
    auto* reader = static_cast<VideoReader*>(reader_.get());
    int64_t offset_us = 0, first_us = 0, last_us = 0, frame_us = 0, decoded = 0;
    while (!queue_->closed()) {
      std::optional<Frame> frame = reader->read();
      if (!frame) {
        if (decoded == 0) throw Error("overlay " + path_ + ": the clip has no decodable frame");
        if (!playback_.loop) break;
        // Loop: the next pass starts one frame duration after the last frame.
        offset_us += last_us - first_us + std::max<int64_t>(frame_us, 1);
        reader->seek(playback_.start_us);
        decoded = 0;
        continue;
      }
      if (decoded == 0) first_us = frame->pts_us;
      if (decoded > 0) frame_us = frame->pts_us - last_us;
      last_us = frame->pts_us;
      ++decoded;
      frame->pts_us += offset_us;
      if (!queue_->push(std::move(*frame))) break;
    }
  } catch (...) {
    error_ = std::current_exception();
  }
  queue_->close();
}

const ImageSource& OverlayClip::at(int64_t t_us) {
  if (!reader_) return current_;
  if (current_.frame.empty()) {
    auto first = queue_->pop();
    if (!first) {
      if (error_) std::rethrow_exception(error_);
      throw Error("overlay " + path_ + ": the clip has no decodable frame");
    }
    current_.frame = std::move(*first);
    current_.revision = 1;
  }
  while (true) {
    if (!next_) next_ = queue_->pop();
    if (!next_) {
      if (error_) std::rethrow_exception(error_);
      break;
    }
    if (next_->pts_us > t_us) break;
    current_.frame = std::move(*next_);
    next_.reset();
    ++current_.revision;
  }
  return current_;
}

}  // namespace lapar
