#pragma once
// VideoWriter: encodes frames to a file. libx264 by default (yuv420p, crf and preset settable),
// libx265, MPEG-4 Part 2 and lossless FFV1; the container comes from the extension (.mp4 with
// faststart, .mkv, .mov, .avi; a printf pattern such as out_%04d.png, or a single .png, writes
// images). Timestamps are the frames' own pts_us. Fragmented MP4 keeps a crash-safe recording:
// everything up to the last finished fragment stays playable.
//
// Timestamps: pts = pts_us rescaled to the time base (default 1 / frame rate, rounded to the
// nearest tick); they must strictly increase per tick, so variable frame rates need a finer
// WriterOptions::time_base (1/90000 for mp4, mkv is 1 ms anyway). MPEG-4 allows a time base
// denominator up to 65535. Colour: I420 input is copied as it is and tagged with
// WriterOptions::matrix / range (set them to the planes' own); BGR / RGBA input is converted
// with that matrix. PNG sequences number from 0. FFV1 does not fit in .mp4 (use .mkv/.mov/.avi).
//
// Expected usage:
//   auto writer = VideoWriter::open("out.mp4", {.width = 1920, .height = 1080});
//   writer->write(frame);   // frame.yuv (I420, no conversion) or frame.image (BGR / RGBA)
//   writer->close();

#include <filesystem>
#include <memory>
#include <string>

#include "media/frame_source.h"

namespace lapar {

enum class VideoCodec { kH264, kH265, kMpeg4, kFfv1, kPng };

// Parses "x264" / "h264", "x265" / "hevc", "mpeg4", "ffv1" (UsageError otherwise).
VideoCodec parseVideoCodec(const std::string& name);
std::string videoCodecName(VideoCodec codec);

struct WriterOptions {
  int width = 0;  // required, even for yuv420p codecs
  int height = 0;
  Rational frame_rate{30, 1};
  Rational time_base{};                  // default: 1 / frame_rate
  VideoCodec codec = VideoCodec::kH264;  // .png outputs switch to kPng automatically
  int crf = 20;  // x264 / x265 quality 0..51; mpeg4 maps it to q = 2^(1 + (crf-18)/6)
  std::string preset = "medium";  // x264 / x265 preset
  int gop = 0;              // keyframe interval in frames; 0 = codec default (2 s when fragmented)
  int threads = 0;          // encoder threads; 0 = automatic
  bool fragmented = false;  // .mp4/.mov only: fragmented MP4, one fragment per GOP, crash-safe
  bool lossless_rgb = false;             // FFV1 only: encode BGR input as RGB, bit-exact
  YuvMatrix matrix = YuvMatrix::kBt709;  // colour tags written to the stream
  YuvRange range = YuvRange::kLimited;
};

class VideoWriter final : public FrameSink {
 public:
  // Throws lapar::Error (cannot create the file, encoder missing, size not supported, ...).
  static std::unique_ptr<VideoWriter> open(const std::filesystem::path& path,
                                           const WriterOptions& options);
  ~VideoWriter() override;
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // Frames must arrive with increasing pts_us and the writer's size. Uses frame.yuv when it is
  // present (copied straight into the encoder's planes), else converts frame.image.
  void write(const Frame& frame) override;
  void close() override;

  int64_t framesWritten() const;
  const std::filesystem::path& path() const;

 private:
  struct Impl;
  explicit VideoWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace lapar
