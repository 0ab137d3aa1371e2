#pragma once
// VideoReader: decodes the first video stream of any file FFmpeg 5.1 can read.
// Threaded decoding, timestamps in microseconds from the stream's time base, seeking, rotation
// metadata, CPU frames (BGR or RGBA via libswscale) and I420 planes for the GPU path.
// Damaged input decodes every frame that can be decoded; stats() says how much was damaged.
// Does NOT decode audio (it only reports that audio exists), and is not thread-safe: one
// thread reads (frames it returns may go anywhere).
//
// Timestamps: pts_us = (best_effort_timestamp - stream start_time) in microseconds, so the first
// frame is at 0 whenever it starts the stream (every file lapar writes; an AVI with B-frames,
// which stores no pts, may start one frame late by FFmpeg's guess). pts_us strictly increases:
// a frame whose timestamp is missing or not after the previous one gets previous + 1/frame rate.
// Index: 0, 1, 2, ... in decode order (frames lost to damage leave no gap in it). After seek()
// it is exact for any part of the file already read from the start, and otherwise estimated
// from pts_us and the nominal frame rate (exact for constant frame rate).
// I420: Frame::yuv is a zero-copy view of the decoder's frame when the stream decodes to
// yuv420p / yuvj420p and no rotation applies (YuvPlanes::owner then holds the decoder frame;
// the planes outlive the reader). Other formats and rotated video are converted into new Mats
// (owner empty). Rotation turns images and planes clockwise by info().rotation_deg.
// CPU images use swscale's SIMD path with the stream's matrix and range (1080p: ~0.4 ms), which
// may differ from an exact conversion by a few code values on saturated colours.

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

  // The next read() returns the first frame with pts_us >= target_us (or the end). Seeks back
  // to a keyframe (av_seek_frame) and decodes forward inside this call. Throws lapar::Error when
  // the input cannot seek.
  void seek(int64_t target_us);

 private:
  struct Impl;
  explicit VideoReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace lapar
