#include "media/ffmpeg/stream_decoder.h"

extern "C" {
#include <libavutil/display.h>
#include <libavutil/pixdesc.h>
}

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "media/error.h"

namespace lapar {

namespace {

// Past this many errors in a row without a decoded frame, the rest of the input is garbage.
constexpr int kMaxConsecutiveErrors = 100;

Rational toRational(AVRational r) { return Rational{r.num, r.den}; }

std::string describeStreams(const AVFormatContext& input) {
  std::string text =
      std::to_string(input.nb_streams) + (input.nb_streams == 1 ? " stream" : " streams");
  for (unsigned i = 0; i < input.nb_streams; ++i) {
    const AVCodecParameters* par = input.streams[i]->codecpar;
    const char* type = av_get_media_type_string(par->codec_type);
    text += (i == 0 ? ": #" : ", #") + std::to_string(i) + " " + (type ? type : "unknown") + " " +
            avcodec_get_name(par->codec_id);
    if (input.streams[i]->disposition & AV_DISPOSITION_ATTACHED_PIC) text += " (cover picture)";
  }
  return text;
}

int findFirstVideoStream(const AVFormatContext& input) {
  for (unsigned i = 0; i < input.nb_streams; ++i) {
    const AVStream* st = input.streams[i];
    if (st->codecpar->codec_type == AVMEDIA_TYPE_VIDEO &&
        !(st->disposition & AV_DISPOSITION_ATTACHED_PIC)) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

int displayRotationClockwise(const AVStream& stream) {
  size_t size = 0;
  const uint8_t* matrix = av_stream_get_side_data(&stream, AV_PKT_DATA_DISPLAYMATRIX, &size);
  if (matrix == nullptr || size < 9 * sizeof(int32_t)) return 0;
  const double counter_clockwise =
      av_display_rotation_get(reinterpret_cast<const int32_t*>(matrix));
  if (std::isnan(counter_clockwise)) return 0;
  const int clockwise = static_cast<int>(std::lround(-counter_clockwise / 90.0)) * 90;
  return ((clockwise % 360) + 360) % 360;
}

std::string timeText(int64_t ts, AVRational time_base) {
  if (ts == AV_NOPTS_VALUE) return "unknown time";
  char text[32];
  std::snprintf(text, sizeof(text), "%.3f s", ts * av_q2d(time_base));
  return text;
}

}  // namespace

OpenedInput openInput(const std::string& url, const AVInputFormat* format, AVDictionary** options,
                      std::chrono::milliseconds timeout) {
  OpenedInput opened;
  opened.deadline = std::make_unique<ff::Deadline>();
  AVFormatContext* context = avformat_alloc_context();
  if (context == nullptr) throw std::bad_alloc();
  context->interrupt_callback = opened.deadline->callback();
  ff::LogCapture log;
  opened.deadline->arm(timeout);
  // On failure avformat_open_input frees the context itself.
  opened.error = avformat_open_input(&context, url.c_str(), format, options);
  opened.deadline->disarm();
  if (opened.error >= 0) opened.context.reset(context);
  opened.log = log.text();
  return opened;
}

StreamDecoder::StreamDecoder(OpenedInput input, std::string path, const Options& options)
    : deadline_(std::move(input.deadline)),
      input_(std::move(input.context)),
      path_(std::move(path)),
      options_(options),
      packet_(ff::allocPacket()),
      frame_(ff::allocFrame()) {
  {
    ff::LogCapture log;
    deadline_->arm(std::chrono::milliseconds(30000));
    const int ret = avformat_find_stream_info(input_.get(), nullptr);
    deadline_->disarm();
    if (ret < 0) throw Error(ff::avError("avformat_find_stream_info", path_, ret) + log.suffix());
  }
  const int index = findFirstVideoStream(*input_);
  if (index < 0) {
    throw Error("\"" + path_ + "\" has no video stream (it has " + describeStreams(*input_) + ")");
  }
  stream_ = input_->streams[index];
  for (unsigned i = 0; i < input_->nb_streams; ++i) {
    if (static_cast<int>(i) != index) input_->streams[i]->discard = AVDISCARD_ALL;
  }
  rotation_cw_ = displayRotationClockwise(*stream_);
  openDecoder(options.threads);
}

void StreamDecoder::openDecoder(int threads) {
  const AVCodecParameters* par = stream_->codecpar;
  const AVCodec* decoder = avcodec_find_decoder(par->codec_id);
  if (decoder == nullptr) {
    throw Error("\"" + path_ + "\": this FFmpeg build has no decoder for video codec " +
                avcodec_get_name(par->codec_id));
  }
  codec_.reset(avcodec_alloc_context3(decoder));
  if (!codec_) throw std::bad_alloc();
  int ret = avcodec_parameters_to_context(codec_.get(), par);
  if (ret < 0) throw Error(ff::avError("avcodec_parameters_to_context", path_, ret));
  codec_->pkt_timebase = stream_->time_base;
  codec_->thread_count = threads;
  // Frame threads delay output by one frame per thread: fine for files, not for a live camera.
  codec_->thread_type = options_.live ? FF_THREAD_SLICE : FF_THREAD_FRAME | FF_THREAD_SLICE;
  codec_->flags |= AV_CODEC_FLAG_OUTPUT_CORRUPT;  // concealed frames count as damaged, not lost
  ff::LogCapture log;
  ret = avcodec_open2(codec_.get(), decoder, nullptr);
  if (ret < 0) {
    throw Error("\"" + path_ + "\": " + decoder->name + ": " +
                ff::avError("avcodec_open2", path_, ret) + log.suffix());
  }
}

AVFrame* StreamDecoder::next() {
  av_frame_unref(frame_.get());
  while (!finished_) {
    const int ret = avcodec_receive_frame(codec_.get(), frame_.get());
    if (ret == 0) {
      noteFrame();
      return frame_.get();
    }
    if (ret == AVERROR_EOF) {
      finished_ = true;
    } else if (ret != AVERROR(EAGAIN)) {
      noteError("avcodec_receive_frame", ret);
    } else if (draining_) {
      finished_ = true;  // a drained decoder must not ask for more input; never spin
    } else {
      feedDecoder();
    }
  }
  return nullptr;
}

void StreamDecoder::feedDecoder() {
  while (!finished_ && !draining_) {
    if (!packet_pending_ && !readPacket()) {
      startDrain();
      return;
    }
    const bool corrupt = (packet_->flags & AV_PKT_FLAG_CORRUPT) != 0;
    const int ret = avcodec_send_packet(codec_.get(), packet_.get());
    packet_pending_ = ret == AVERROR(EAGAIN);
    if (packet_pending_) return;
    const int64_t pts = packet_->pts;
    av_packet_unref(packet_.get());
    if (ret < 0) {
      noteError("avcodec_send_packet", ret);
      last_error_ += " at packet time " + timeText(pts, stream_->time_base);
      continue;
    }
    if (corrupt) ++stats_.damaged_packets;  // short read; the decoder took what was there
    return;
  }
}

bool StreamDecoder::readPacket() {
  const auto give_up = std::chrono::steady_clock::now() + options_.read_timeout;
  ff::LogCapture log;  // FFmpeg's words for a cut file, e.g. "File ended prematurely"
  while (true) {
    deadline_->arm(options_.read_timeout);
    int ret = av_read_frame(input_.get(), packet_.get());
    deadline_->disarm();
    if (ret == AVERROR(EAGAIN) && std::chrono::steady_clock::now() > give_up) ret = AVERROR_EXIT;
    if (ret == AVERROR_EOF) {
      if (!options_.live && last_packet_short_) endEarly("the file ends inside a packet", log);
      if (!options_.live && !last_packet_short_ && indexPointsPastTheEnd())
        endEarly("the file ends before packets its index lists", log);
      if (!options_.live && !stats_.truncated) endsBeforeItsDuration(log);
      return false;
    }
    if (ret == AVERROR_EXIT) {
      throw Error("\"" + path_ + "\": no data within " +
                  std::to_string(options_.read_timeout.count()) + " ms (av_read_frame timed out)");
    }
    if (ret == AVERROR(EAGAIN)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    if (ret < 0) {
      if (options_.live) throw Error(ff::avError("av_read_frame", path_, ret));
      if (atEndOfFile()) {
        endEarly("a read error at the end of the file", log);
        return false;
      }
      noteError("av_read_frame", ret);
      if (finished_) return false;
      continue;
    }
    if (packet_->stream_index == stream_->index) {
      last_packet_short_ = (packet_->flags & AV_PKT_FLAG_CORRUPT) != 0;
      notePacketEnd();
      return true;
    }
    av_packet_unref(packet_.get());
  }
}

bool StreamDecoder::atEndOfFile() const {
  AVIOContext* pb = input_->pb;
  if (pb == nullptr) return false;
  if (avio_feof(pb)) return true;
  const int64_t size = avio_size(pb);
  return size > 0 && avio_tell(pb) >= size;
}

// A cut file ends with a clean EOF in most demuxers; its index still lists the missing packets.
bool StreamDecoder::indexPointsPastTheEnd() const {
  const int64_t file_size = input_->pb != nullptr ? avio_size(input_->pb) : -1;
  if (file_size <= 0) return false;
  const int entries = avformat_index_get_entries_count(stream_);
  for (int i = entries - 1; i >= 0; --i) {
    const AVIndexEntry* entry = avformat_index_get_entry(stream_, i);
    if (entry != nullptr && entry->pos + entry->size > file_size) return true;
  }
  return false;
}

void StreamDecoder::noteFrame() {
  ++stats_.frames_decoded;
  consecutive_errors_ = 0;
  if ((frame_->flags & AV_FRAME_FLAG_CORRUPT) || frame_->decode_error_flags != 0) {
    ++stats_.damaged_frames;
  }
}

void StreamDecoder::noteError(const std::string& op, int code) {
  ++stats_.damaged_packets;
  last_error_ = ff::avError(op, path_, code);
  if (++consecutive_errors_ < kMaxConsecutiveErrors) return;
  if (stats_.frames_decoded == 0) {
    throw Error("\"" + path_ + "\": could not decode any frame (" +
                std::to_string(consecutive_errors_) + " errors in a row; last: " + last_error_ +
                ")");
  }
  // The rest is undecodable: end the stream here.
  stats_.truncated = true;
  ending_ = "decoding gave up after " + std::to_string(consecutive_errors_) + " errors in a row";
  finished_ = true;
}

void StreamDecoder::notePacketEnd() {
  if (packet_->pts == AV_NOPTS_VALUE) return;
  const int64_t start = stream_->start_time != AV_NOPTS_VALUE ? stream_->start_time : 0;
  const int64_t end = packet_->pts + std::max<int64_t>(packet_->duration, 0) - start;
  packets_end_us_ = std::max(packets_end_us_, av_rescale_q(end, stream_->time_base, AV_TIME_BASE_Q));
}

// A file cut short often ends with a clean EOF (Matroska, MPEG-TS); its header still gives the
// whole duration. Only the video stream's own duration counts, or the container's when the
// video is its only stream (an audio track may run longer).
void StreamDecoder::endsBeforeItsDuration(const ff::LogCapture& log) {
  int64_t promised_us = -1;
  if (stream_->duration > 0 && stream_->duration != AV_NOPTS_VALUE)
    promised_us = av_rescale_q(stream_->duration, stream_->time_base, AV_TIME_BASE_Q);
  else if (input_->nb_streams == 1 && input_->duration > 0)
    promised_us = input_->duration;
  if (promised_us <= 0 || packets_end_us_ < 0) return;
  const double missing_s = (promised_us - packets_end_us_) / 1e6;
  if (missing_s <= std::max(kEndTolerance_s, kEndTolerance_fraction * promised_us / 1e6)) return;
  char how[128];
  std::snprintf(how, sizeof(how), "the file ends at %.3f s of the %.3f s its header gives",
                packets_end_us_ / 1e6, promised_us / 1e6);
  endEarly(how, log);
}

void StreamDecoder::endEarly(const std::string& how, const ff::LogCapture& log) {
  stats_.truncated = true;
  ending_ = how + log.suffix();
}

DecodeStats StreamDecoder::stats() const {
  DecodeStats stats = stats_;
  stats.reason = ending_;
  if (!last_error_.empty()) stats.reason += (ending_.empty() ? "" : "; last error: ") + last_error_;
  return stats;
}

void StreamDecoder::startDrain() {
  const int ret = avcodec_send_packet(codec_.get(), nullptr);
  draining_ = true;
  if (ret < 0 && ret != AVERROR_EOF) finished_ = true;
}

void StreamDecoder::seek(int64_t stream_ts) {
  deadline_->arm(options_.read_timeout);
  const int ret = av_seek_frame(input_.get(), stream_->index, stream_ts, AVSEEK_FLAG_BACKWARD);
  deadline_->disarm();
  if (ret < 0) {
    throw Error(ff::avError("av_seek_frame", path_, ret) + " seeking to " +
                timeText(stream_ts, stream_->time_base));
  }
  avcodec_flush_buffers(codec_.get());
  av_packet_unref(packet_.get());
  packet_pending_ = false;
  draining_ = false;
  finished_ = false;
  consecutive_errors_ = 0;
}

StreamInfo StreamDecoder::describe(int applied_rotation_cw) const {
  const AVCodecParameters* par = stream_->codecpar;
  StreamInfo info;
  info.path = path_;
  info.container = input_->iformat->name;
  info.codec = avcodec_get_name(par->codec_id);
  const char* pix_fmt = av_get_pix_fmt_name(static_cast<AVPixelFormat>(par->format));
  info.pixel_format = pix_fmt ? pix_fmt : "unknown";
  const bool swap = applied_rotation_cw == 90 || applied_rotation_cw == 270;
  info.width = swap ? par->height : par->width;
  info.height = swap ? par->width : par->height;
  info.rotation_deg = applied_rotation_cw;
  const AVRational rate = stream_->avg_frame_rate.num > 0 && stream_->avg_frame_rate.den > 0
                              ? stream_->avg_frame_rate
                              : stream_->r_frame_rate;
  if (rate.num > 0 && rate.den > 0) info.frame_rate = toRational(rate);
  info.time_base = toRational(stream_->time_base);
  if (!options_.live) {
    if (stream_->duration != AV_NOPTS_VALUE && stream_->duration > 0) {
      info.duration_us = av_rescale_q(stream_->duration, stream_->time_base, ff::kMicroseconds);
    } else if (input_->duration != AV_NOPTS_VALUE && input_->duration > 0) {
      info.duration_us = av_rescale_q(input_->duration, AV_TIME_BASE_Q, ff::kMicroseconds);
    }
    if (stream_->nb_frames > 0) {
      info.frame_count = stream_->nb_frames;
    } else if (info.duration_us > 0 && info.frame_rate.valid()) {
      info.frame_count = std::llround(info.duration_us * info.frame_rate.toDouble() / 1e6);
    }
  }
  info.bit_rate = par->bit_rate > 0 ? par->bit_rate : input_->bit_rate;
  for (unsigned i = 0; i < input_->nb_streams; ++i) {
    if (input_->streams[i]->codecpar->codec_type == AVMEDIA_TYPE_AUDIO) ++info.audio_streams;
  }
  info.has_audio = info.audio_streams > 0;
  const auto format = static_cast<AVPixelFormat>(par->format);
  if (ff::isRgb(format)) {  // the I420 made from it: limited range, the usual matrix
    info.matrix = defaultMatrixForHeight(par->height);
    info.range = YuvRange::kLimited;
  } else {
    info.matrix = ff::matrixFromTag(par->color_space, par->height);
    info.range = ff::rangeFromTag(par->color_range, format);
  }
  return info;
}

}  // namespace lapar
