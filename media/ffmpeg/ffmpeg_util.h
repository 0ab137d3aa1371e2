#pragma once
// Private to media/: move-only RAII handles for FFmpeg objects, error-message builders, a
// per-thread capture of FFmpeg's log lines (so an exception can quote "moov atom not found"),
// a deadline for AVIOInterruptCB, and the colour-tag mappings between FFmpeg and lapar.
// Never include this from a public header: FFmpeg types must not leak out of media/.

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/pixfmt.h>
#include <libswscale/swscale.h>
}

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "media/frame.h"

namespace lapar::ff {

// FFmpeg's time base for lapar's microsecond timestamps.
inline constexpr AVRational kMicroseconds{1, 1000000};
// A timestamp not known yet (FFmpeg's AV_NOPTS_VALUE has the same value).
inline constexpr int64_t kUnset = INT64_MIN;

struct InputContextDeleter {
  void operator()(AVFormatContext* c) const { avformat_close_input(&c); }
};
struct OutputContextDeleter {
  void operator()(AVFormatContext* c) const;  // closes the AVIO (if any) and frees the context
};
struct CodecContextDeleter {
  void operator()(AVCodecContext* c) const { avcodec_free_context(&c); }
};
struct FrameDeleter {
  void operator()(AVFrame* f) const { av_frame_free(&f); }
};
struct PacketDeleter {
  void operator()(AVPacket* p) const { av_packet_free(&p); }
};
struct SwsDeleter {
  void operator()(SwsContext* s) const { sws_freeContext(s); }
};
struct DictionaryDeleter {
  void operator()(AVDictionary* d) const { av_dict_free(&d); }
};

using InputContextPtr = std::unique_ptr<AVFormatContext, InputContextDeleter>;
using OutputContextPtr = std::unique_ptr<AVFormatContext, OutputContextDeleter>;
using CodecContextPtr = std::unique_ptr<AVCodecContext, CodecContextDeleter>;
using FramePtr = std::unique_ptr<AVFrame, FrameDeleter>;
using PacketPtr = std::unique_ptr<AVPacket, PacketDeleter>;
using SwsPtr = std::unique_ptr<SwsContext, SwsDeleter>;

// Throw std::bad_alloc instead of returning null.
FramePtr allocFrame();
PacketPtr allocPacket();

// FFmpeg's text for an error code (what av_err2str gives, which C++ cannot use).
std::string errorText(int code);
// `op("path"): text`, e.g. avformat_open_input("x.mp4"): Invalid data found when processing input
std::string avError(const std::string& op, const std::string& path, int code);

// Sends FFmpeg's log through lapar's callback (once per process). While a LogCapture lives on a
// thread, error-level lines logged on that thread are also collected for exception messages.
void installLogCallback();

class LogCapture {
 public:
  LogCapture();
  ~LogCapture();
  LogCapture(const LogCapture&) = delete;
  LogCapture& operator=(const LogCapture&) = delete;
  // The collected lines joined by "; ", or "" when FFmpeg logged no error.
  const std::string& text() const { return text_; }
  // " (line; line)" or "" — ready to append to a message.
  std::string suffix() const { return text_.empty() ? "" : " (" + text_ + ")"; }
  void append(const std::string& line);

 private:
  std::string text_;
  LogCapture* previous_;
};

// A deadline checked by FFmpeg's AVIOInterruptCB: blocking I/O gives up once it has passed.
class Deadline {
 public:
  void arm(std::chrono::milliseconds timeout) {
    until_ = Clock::now() + timeout;
    armed_ = true;
  }
  void disarm() { armed_ = false; }
  bool expired() const { return armed_ && Clock::now() > until_; }
  AVIOInterruptCB callback() { return AVIOInterruptCB{&Deadline::check, this}; }

 private:
  using Clock = std::chrono::steady_clock;
  static int check(void* self) { return static_cast<Deadline*>(self)->expired() ? 1 : 0; }
  Clock::time_point until_{};
  bool armed_ = false;
};

// Colour tags. Untagged video follows defaultMatrixForHeight; yuvj* formats are full range.
YuvMatrix matrixFromTag(AVColorSpace space, int height);
YuvRange rangeFromTag(AVColorRange range, AVPixelFormat format);
AVColorSpace colorSpaceTag(YuvMatrix matrix);
AVColorPrimaries colorPrimariesTag(YuvMatrix matrix);
AVColorTransferCharacteristic colorTransferTag(YuvMatrix matrix);
AVColorRange colorRangeTag(YuvRange range);
const int* swsCoefficients(YuvMatrix matrix);

// RGB or palette formats (their colour tags say nothing about the I420 lapar makes of them).
bool isRgb(AVPixelFormat format);

// yuvj420p -> yuv420p etc. (swscale wants the range set separately, not by the format).
AVPixelFormat withoutJpegRange(AVPixelFormat format);

// A swscale context for one conversion, rebuilt only when the sizes, formats or colour details
// change. Colour: `matrix` and the ranges describe the YUV side; RGB is always full range.
class Scaler {
 public:
  struct Spec {
    int src_w = 0, src_h = 0;
    AVPixelFormat src_format = AV_PIX_FMT_NONE;
    int dst_w = 0, dst_h = 0;
    AVPixelFormat dst_format = AV_PIX_FMT_NONE;
    YuvMatrix matrix = YuvMatrix::kBt709;
    YuvRange src_range = YuvRange::kLimited;
    YuvRange dst_range = YuvRange::kLimited;
    // swscale's SIMD yuv -> rgb path: 1080p in 0.4 ms instead of 10 ms, within 4 code values.
    bool fast = false;
    bool operator==(const Spec&) const = default;
  };
  void scale(const Spec& spec, const uint8_t* const src[], const int src_stride[],
             uint8_t* const dst[], const int dst_stride[]);

 private:
  SwsPtr context_;
  Spec spec_;
};

}  // namespace lapar::ff
