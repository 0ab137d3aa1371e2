#pragma once
// VideoReader: decodes the first video stream of any file FFmpeg 5.1 can read.
// Threaded decoding, timestamps in microseconds from the stream's time base, seeking, rotation
// metadata, CPU frames (BGR or RGBA via libswscale) and I420 planes for the GPU path.
// Damaged input decodes every frame that can be decoded; stats() says how much was damaged.
// Does NOT decode audio (it only reports that audio exists).

#include <filesystem>
#include <memory>

#include "media/frame_source.h"

namespace lapar {

class VideoReader final : public FrameSource {
 public:
  // Throws lapar::Error naming the file and the reason (missing, a directory, empty, not a
  // media file, no video stream, unsupported codec, ...).
  static std::unique_ptr<VideoReader> open(const std::filesystem::path& path,
                                           const SourceOptions& options = {});
  ~VideoReader() override;
  VideoReader(const VideoReader&) = delete;
  VideoReader& operator=(const VideoReader&) = delete;

  std::optional<Frame> read() override;
  const StreamInfo& info() const override;
  DecodeStats stats() const override;

  // The next read() returns the first frame with pts_us >= target_us (or the end).
  void seek(int64_t target_us);

 private:
  struct Impl;
  explicit VideoReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace lapar
