#pragma once
// Private to media/: the demux + decode loop shared by VideoReader and CameraSource.
// Takes an opened input, picks its first video stream, decodes it on FFmpeg's threads with the
// send/receive loop (flushing with a null packet at the end), counts damaged packets and
// frames, and gives up rather than spins on endless errors. Blocking reads run under a deadline.
// It hands out decoded AVFrames; it does NOT convert pixels or compute lapar timestamps.

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "media/ffmpeg/ffmpeg_util.h"
#include "media/frame_source.h"

namespace lapar {

// An input opened by avformat_open_input under a deadline. error < 0 on failure (context null);
// log holds the error lines FFmpeg printed meanwhile.
struct OpenedInput {
  std::unique_ptr<ff::Deadline> deadline;
  ff::InputContextPtr context;
  int error = 0;
  std::string log;
};
OpenedInput openInput(const std::string& url, const AVInputFormat* format, AVDictionary** options,
                      std::chrono::milliseconds timeout);

class StreamDecoder {
 public:
  struct Options {
    int threads = 0;    // 0 = FFmpeg's automatic choice (one per core)
    bool live = false;  // cameras: read errors stop the stream instead of counting as damage
    std::chrono::milliseconds read_timeout{10000};
  };

  // Throws lapar::Error naming `path` (stream info unreadable, no video stream, no decoder).
  StreamDecoder(OpenedInput input, std::string path, const Options& options);
  StreamDecoder(const StreamDecoder&) = delete;
  StreamDecoder& operator=(const StreamDecoder&) = delete;

  // The next decoded frame, valid until the next call; nullptr at the end of the stream.
  AVFrame* next();
  // av_seek_frame backward to the keyframe at or before `stream_ts` and flush the decoder.
  void seek(int64_t stream_ts);

  const AVStream& stream() const { return *stream_; }
  DecodeStats stats() const;
  // Clockwise rotation (0/90/180/270) the display matrix asks for.
  int rotationClockwise() const { return rotation_cw_; }
  // StreamInfo with the size after `applied_rotation_cw`.
  StreamInfo describe(int applied_rotation_cw) const;

 private:
  void openDecoder(int threads);
  void feedDecoder();
  bool readPacket();
  bool atEndOfFile() const;
  bool indexPointsPastTheEnd() const;
  void noteFrame();
  void noteError(const std::string& op, int code);
  void endEarly(const std::string& how, const ff::LogCapture& log);
  void notePacketEnd();
  void endsBeforeItsDuration(const ff::LogCapture& log);

  // A clean EOF this far before the header's duration is a cut file: more than the rounding of
  // container durations and the last frame's length, less than a lost second of video.
  static constexpr double kEndTolerance_s = 0.25;
  static constexpr double kEndTolerance_fraction = 0.02;
  void startDrain();

  std::unique_ptr<ff::Deadline> deadline_;
  ff::InputContextPtr input_;
  std::string path_;
  Options options_;
  AVStream* stream_ = nullptr;
  ff::CodecContextPtr codec_;
  ff::PacketPtr packet_;
  ff::FramePtr frame_;
  bool packet_pending_ = false;     // the decoder refused packet_ with EAGAIN: send it again
  bool draining_ = false;           // the null packet was sent
  bool finished_ = false;           // the decoder returned EOF (or we gave up)
  bool last_packet_short_ = false;  // the demuxer hit the end of the file inside it
  int consecutive_errors_ = 0;
  std::string last_error_;
  int64_t packets_end_us_ = -1;  // the latest end of a video packet read, from the stream start
  std::string ending_;  // how the file ended early, with FFmpeg's own words
  int rotation_cw_ = 0;
  DecodeStats stats_;
};

}  // namespace lapar
