#pragma once
// FrameSource / FrameSink: the two ends of every pipeline. Files, image sequences and cameras
// are sources; video files and windows are sinks.
//
// Expected usage:
//   auto source = openFrameSource("in.mp4", {.want_yuv = true});
//   while (auto frame = source->read()) { ... }

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "media/frame.h"

namespace lapar {

enum class PixelFormat { kBgr8, kRgba8 };

struct SourceOptions {
  bool want_image = true;  // fill Frame::image (CPU pixels)
  PixelFormat image_format = PixelFormat::kBgr8;
  bool want_yuv = false;       // fill Frame::yuv (I420 planes, converted if the codec's are not)
  int threads = 0;             // decoder threads; 0 = one per core
  bool apply_rotation = true;  // honour the stream's display-matrix rotation
  Rational frame_rate{};       // image sequences: frames per second (default 30)
};

struct StreamInfo {
  std::string path;
  std::string container;  // e.g. "mov,mp4,m4a,3gp,3g2,mj2"
  std::string codec;      // e.g. "h264"
  std::string pixel_format;
  int width = 0;  // after rotation
  int height = 0;
  int rotation_deg = 0;      // clockwise rotation applied to decoded frames (0, 90, 180, 270)
  Rational frame_rate{};     // nominal (average) frame rate
  Rational time_base{};      // the stream's own time base
  int64_t duration_us = -1;  // -1 when unknown (live cameras)
  int64_t frame_count = -1;  // from the container, or estimated from duration; -1 when unknown
  int64_t bit_rate = 0;
  bool has_audio = false;
  int audio_streams = 0;
  YuvMatrix matrix = YuvMatrix::kBt709;
  YuvRange range = YuvRange::kLimited;
};

struct DecodeStats {
  int64_t frames_decoded = 0;   // frames the decoder produced (with those a seek skipped)
  int64_t damaged_packets = 0;  // packets the decoder rejected (skipped, decoding went on)
  int64_t damaged_frames = 0;   // frames the decoder flagged corrupt (still returned)
  bool truncated = false;       // the container ended early (read error before a clean EOF)
  int64_t last_good_index = -1;    // the last frame read whole (not flagged corrupt); -1: none
  int64_t last_good_pts_us = -1;   // its pts_us
  std::string reason;              // why: FFmpeg's words for the last error, or how the file ended
};

// A one-line warning for a source that was read as far as it could be ("" when it was read
// cleanly): names the input, the last good frame and the reason. Pipelines print it and still
// exit 0 with what they made of the readable part.
std::string decodeWarning(const std::string& input, const DecodeStats& stats);

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Next frame, or nullopt at the end. Throws lapar::Error on a failure that stops reading.
  // pts_us strictly increases from one frame to the next.
  virtual std::optional<Frame> read() = 0;
  virtual const StreamInfo& info() const = 0;
  virtual DecodeStats stats() const { return {}; }
  // True for live sources (cameras): pipelines may drop stale frames.
  virtual bool live() const { return false; }
};

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual void write(const Frame& frame) = 0;
  // Flushes and finalises; safe to call twice. Destructors call it too.
  virtual void close() = 0;
};

// Opens a file (FFmpeg), an image sequence (printf pattern such as frames/%04d.png, or a
// folder of PNG/JPEG files) or a V4L2 camera (/dev/videoN, or any character device).
// Throws lapar::Error.
std::unique_ptr<FrameSource> openFrameSource(const std::string& spec,
                                             const SourceOptions& options = {});

}  // namespace lapar
