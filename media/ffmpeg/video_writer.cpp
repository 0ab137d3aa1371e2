#include "media/ffmpeg/video_writer.h"

extern "C" {
#include <libavutil/opt.h>
}

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <iostream>

#include "media/error.h"
#include "media/ffmpeg/ffmpeg_util.h"
#include "media/message_text.h"

namespace lapar {

namespace {

constexpr const char* kSupportedExtensions = ".mp4, .mkv, .mov, .avi, .png";

// What the file name asks for: which muxer, and whether it holds images or a video.
struct OutputKind {
  const char* muxer = nullptr;
  bool images = false;        // image2: a printf pattern or a single .png
  bool single_image = false;  // one .png, overwritten by every frame (image2's update=1)
  bool mp4_family = false;    // .mp4 / .mov: faststart or fragmented
};


OutputKind outputKindFor(const std::filesystem::path& path) {
  const std::string ext = lowercase(path.extension().string());
  if (ext == ".mp4") return {"mp4", false, false, true};
  if (ext == ".mov") return {"mov", false, false, true};
  if (ext == ".mkv") return {"matroska"};
  if (ext == ".avi") return {"avi"};
  if (ext == ".png") {
    const bool pattern = av_filename_number_test(path.string().c_str()) != 0;
    return {"image2", true, !pattern, false};
  }
  throw UsageError("cannot write \"" + path.string() + "\": unsupported output extension \"" +
                   (ext.empty() ? std::string("(none)") : ext) +
                   "\" (supported: " + kSupportedExtensions + ")");
}

const char* encoderName(VideoCodec codec) {
  switch (codec) {
    case VideoCodec::kH264:
      return "libx264";
    case VideoCodec::kH265:
      return "libx265";
    case VideoCodec::kMpeg4:
      return "mpeg4";
    case VideoCodec::kFfv1:
      return "ffv1";
    case VideoCodec::kPng:
      return "png";
  }
  return "libx264";
}

AVPixelFormat encoderPixelFormat(const WriterOptions& options) {
  if (options.codec == VideoCodec::kPng) return AV_PIX_FMT_RGB24;
  if (options.codec == VideoCodec::kFfv1 && options.lossless_rgb) return AV_PIX_FMT_BGR0;
  return AV_PIX_FMT_YUV420P;
}

// MPEG-4 Part 2 has no CRF: a fixed quantiser that, like CRF, doubles every 6 steps
// (crf 18 -> q 2, 24 -> q 4, 30 -> q 8, 36 -> q 16).
int mpeg4Qscale(int crf) {
  const double q = std::pow(2.0, 1.0 + (crf - 18) / 6.0);
  return std::clamp(static_cast<int>(std::lround(q)), 1, 31);
}

}  // namespace

VideoCodec parseVideoCodec(const std::string& name) {
  const std::string n = lowercase(name);
  if (n == "x264" || n == "h264" || n == "libx264" || n == "avc") return VideoCodec::kH264;
  if (n == "x265" || n == "hevc" || n == "h265" || n == "libx265") return VideoCodec::kH265;
  if (n == "mpeg4") return VideoCodec::kMpeg4;
  if (n == "ffv1") return VideoCodec::kFfv1;
  if (n == "png") return VideoCodec::kPng;
  throw UsageError("unknown video codec \"" + name +
                   "\" (supported: h264 (x264), hevc (x265), mpeg4, ffv1, png)");
}

std::string videoCodecName(VideoCodec codec) {
  switch (codec) {
    case VideoCodec::kH264:
      return "h264";
    case VideoCodec::kH265:
      return "hevc";
    case VideoCodec::kMpeg4:
      return "mpeg4";
    case VideoCodec::kFfv1:
      return "ffv1";
    case VideoCodec::kPng:
      return "png";
  }
  return "h264";
}

struct VideoWriter::Impl {
  Impl(std::filesystem::path output_path, const WriterOptions& writer_options)
      : path(std::move(output_path)),
        options(writer_options),
        kind(outputKindFor(path)),
        packet(ff::allocPacket()) {}

  std::string where() const { return "cannot write " + inQuotes(path); }

  void validate() {
    if (kind.images) options.codec = VideoCodec::kPng;
    if (options.codec == VideoCodec::kPng && !kind.images) {
      throw UsageError(where() + ": the png codec writes .png images, not a video file");
    }
    if (options.width <= 0 || options.height <= 0) {
      throw UsageError(where() + ": width and height must be positive (got " +
                       sizeText(options.width, options.height) + ")");
    }
    if (encoderPixelFormat(options) == AV_PIX_FMT_YUV420P &&
        (options.width % 2 != 0 || options.height % 2 != 0) && options.codec != VideoCodec::kFfv1) {
      throw UsageError(where() + ": 4:2:0 video needs an even width and height (got " +
                       sizeText(options.width, options.height) + ")");
    }
    if (!options.frame_rate.valid()) {
      throw UsageError(where() + ": frame rate must be positive (got " +
                       std::to_string(options.frame_rate.num) + "/" +
                       std::to_string(options.frame_rate.den) + ")");
    }
    if (options.time_base.num != 0 && !options.time_base.valid()) {
      throw UsageError(where() + ": time base must be positive");
    }
    if (options.crf < 0 || options.crf > 51) {
      throw UsageError(where() + ": crf must be in 0..51 (got " + std::to_string(options.crf) +
                       ")");
    }
    if (options.fragmented && !kind.mp4_family) {
      throw UsageError(where() + ": fragmented output needs a .mp4 or .mov file");
    }
    // (avformat_query_codec cannot tell: it says no to FFV1 in .mov, which works.)
    if (options.codec == VideoCodec::kFfv1 && std::string(kind.muxer) == "mp4") {
      throw UsageError(where() + ": ffv1 cannot be stored in .mp4 files (use .mkv, .mov or .avi)");
    }
    if (options.lossless_rgb && options.codec != VideoCodec::kFfv1) {
      throw UsageError(where() + ": lossless_rgb needs the ffv1 codec");
    }
  }

  void open() {
    validate();
    const AVCodec* codec = avcodec_find_encoder_by_name(encoderName(options.codec));
    if (codec == nullptr) {
      throw Error(where() + ": this FFmpeg build has no " + encoderName(options.codec) +
                  " encoder");
    }
    AVFormatContext* context = nullptr;
    int ret = avformat_alloc_output_context2(&context, nullptr, kind.muxer, path.c_str());
    if (ret < 0)
      throw Error(where() + ": " + ff::avError("avformat_alloc_output_context2", path, ret));
    output.reset(context);
    openEncoder(codec);
    addStream();
    openFile();
    writeHeader();
    allocateFrame();
  }

  AVRational encoderTimeBase() const {
    if (options.time_base.valid()) return AVRational{options.time_base.num, options.time_base.den};
    return AVRational{options.frame_rate.den, options.frame_rate.num};
  }

  void openEncoder(const AVCodec* codec) {
    encoder.reset(avcodec_alloc_context3(codec));
    if (!encoder) throw std::bad_alloc();
    encoder->width = options.width;
    encoder->height = options.height;
    encoder->pix_fmt = encoderPixelFormat(options);
    encoder->time_base = encoderTimeBase();
    encoder->framerate = AVRational{options.frame_rate.num, options.frame_rate.den};
    encoder->thread_count = options.threads;
    if (options.gop > 0) {
      encoder->gop_size = options.gop;
    } else if (options.fragmented) {
      encoder->gop_size =
          std::max(1, static_cast<int>(std::lround(2 * options.frame_rate.toDouble())));
    }
    if (encoder->pix_fmt == AV_PIX_FMT_YUV420P) {
      encoder->colorspace = ff::colorSpaceTag(options.matrix);
      encoder->color_primaries = ff::colorPrimariesTag(options.matrix);
      encoder->color_trc = ff::colorTransferTag(options.matrix);
      encoder->color_range = ff::colorRangeTag(options.range);
    } else {
      encoder->colorspace = AVCOL_SPC_RGB;
    }
    if (output->oformat->flags & AVFMT_GLOBALHEADER) encoder->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;

    AVDictionary* codec_options = nullptr;
    const std::string crf = std::to_string(options.crf);
    switch (options.codec) {
      case VideoCodec::kH264:
        av_dict_set(&codec_options, "crf", crf.c_str(), 0);
        av_dict_set(&codec_options, "preset", options.preset.c_str(), 0);
        break;
      case VideoCodec::kH265:
        av_dict_set(&codec_options, "crf", crf.c_str(), 0);
        av_dict_set(&codec_options, "preset", options.preset.c_str(), 0);
        av_dict_set(&codec_options, "x265-params", "log-level=error", 0);
        if (kind.mp4_family) encoder->codec_tag = MKTAG('h', 'v', 'c', '1');  // QuickTime plays it
        break;
      case VideoCodec::kMpeg4:
        encoder->flags |= AV_CODEC_FLAG_QSCALE;
        encoder->global_quality = FF_QP2LAMBDA * mpeg4Qscale(options.crf);
        break;
      case VideoCodec::kFfv1:
        av_dict_set(&codec_options, "level", "3", 0);
        av_dict_set(&codec_options, "slicecrc", "1", 0);  // damage is detected, not decoded
        break;
      case VideoCodec::kPng:
        break;
    }
    std::unique_ptr<AVDictionary, ff::DictionaryDeleter> owned_options;
    ff::LogCapture log;
    const int ret = avcodec_open2(encoder.get(), codec, &codec_options);
    owned_options.reset(codec_options);
    if (ret < 0) {
      throw Error(where() + ": " + codec->name + ": " + ff::avError("avcodec_open2", path, ret) +
                  log.suffix());
    }
    if (AVDictionaryEntry* unused =
            av_dict_get(codec_options, "", nullptr, AV_DICT_IGNORE_SUFFIX)) {
      throw UsageError(where() + ": " + codec->name + " does not accept option " + unused->key +
                       "=" + unused->value);
    }
  }

  void addStream() {
    stream = avformat_new_stream(output.get(), nullptr);
    if (stream == nullptr) throw std::bad_alloc();
    const int ret = avcodec_parameters_from_context(stream->codecpar, encoder.get());
    if (ret < 0)
      throw Error(where() + ": " + ff::avError("avcodec_parameters_from_context", path, ret));
    stream->time_base = encoder->time_base;  // a hint: the muxer may pick a finer one
    stream->avg_frame_rate = encoder->framerate;
  }

  void openFile() {
    if (output->oformat->flags & AVFMT_NOFILE) return;
    const int ret = avio_open(&output->pb, path.c_str(), AVIO_FLAG_WRITE);
    if (ret < 0) throw Error(where() + ": " + ff::avError("avio_open", path, ret));
    created_file = true;
  }

  void writeHeader() {
    AVDictionary* muxer_options = nullptr;
    if (kind.mp4_family) {
      av_dict_set(&muxer_options, "movflags",
                  options.fragmented ? "frag_keyframe+empty_moov+default_base_moof" : "+faststart",
                  0);
    }
    if (options.fragmented) output->flush_packets = 1;  // every fragment reaches the OS at once
    if (kind.single_image) av_dict_set(&muxer_options, "update", "1", 0);
    if (kind.images && !kind.single_image) av_dict_set(&muxer_options, "start_number", "0", 0);
    ff::LogCapture log;
    const int ret = avformat_write_header(output.get(), &muxer_options);
    av_dict_free(&muxer_options);
    if (ret < 0) {
      output.reset();
      if (created_file) std::filesystem::remove(path);
      throw Error(where() + ": " + ff::avError("avformat_write_header", path, ret) + log.suffix());
    }
  }

  void allocateFrame() {
    frame = ff::allocFrame();
    frame->format = encoder->pix_fmt;
    frame->width = encoder->width;
    frame->height = encoder->height;
    const int ret = av_frame_get_buffer(frame.get(), 0);
    if (ret < 0) throw Error(where() + ": " + ff::avError("av_frame_get_buffer", path, ret));
  }

  // The encoder may still hold the previous picture (B-frame reordering): then take fresh
  // buffers rather than let av_frame_make_writable copy pixels that are about to be replaced.
  void makeFrameWritable() {
    if (av_frame_is_writable(frame.get())) return;
    av_frame_unref(frame.get());
    allocateFrame();
  }

  std::string frameName(const Frame& f) const {
    return "frame " + std::to_string(frames_written) + " (index " + std::to_string(f.index) +
           ", pts_us " + std::to_string(f.pts_us) + ")";
  }

  void write(const Frame& f) {
    if (closed) throw UsageError(where() + ": write() after close()");
    if (f.width() != options.width || f.height() != options.height) {
      throw Error(where() + ": " + frameName(f) + " is " + sizeText(f.width(), f.height()) +
                  " but the writer was opened for " + sizeText(options.width, options.height));
    }
    const int64_t pts =
        av_rescale_q_rnd(f.pts_us, ff::kMicroseconds, encoder->time_base,
                         static_cast<AVRounding>(AV_ROUND_NEAR_INF | AV_ROUND_PASS_MINMAX));
    if (last_pts != ff::kUnset && pts <= last_pts) throw nonIncreasing(f, pts);
    makeFrameWritable();
    if (!f.yuv.empty() && encoder->pix_fmt == AV_PIX_FMT_YUV420P) {
      copyPlanes(f);
    } else if (!f.image.empty()) {
      convertImage(f);
    } else if (!f.yuv.empty()) {
      convertPlanes(f);
    } else {
      throw Error(where() + ": " + frameName(f) + " has no pixels");
    }
    frame->pts = pts;
    encode(frame.get());
    last_pts = pts;
    last_pts_us = f.pts_us;
    ++frames_written;
  }

  Error nonIncreasing(const Frame& f, int64_t pts) const {
    std::string text = where() + ": " + frameName(f) +
                       " does not come after the previous frame (pts_us " +
                       std::to_string(last_pts_us) + "): timestamps must increase";
    if (f.pts_us > last_pts_us) {
      text += " (both round to tick " + std::to_string(pts) + " of the time base " +
              std::to_string(encoder->time_base.num) + "/" +
              std::to_string(encoder->time_base.den) +
              "; set WriterOptions::time_base finer for variable frame rates)";
    }
    return Error(text);
  }

  // The export hot path: plain row copies into the encoder's planes, no conversion.
  void copyPlanes(const Frame& f) {
    const cv::Mat* planes[3] = {&f.yuv.y, &f.yuv.u, &f.yuv.v};
    for (int p = 0; p < 3; ++p) {
      const int w = p == 0 ? options.width : (options.width + 1) / 2;
      const int h = p == 0 ? options.height : (options.height + 1) / 2;
      const cv::Mat& plane = *planes[p];
      if (plane.type() != CV_8UC1 || plane.cols != w || plane.rows != h) {
        throw Error(where() + ": " + frameName(f) + " has a " + sizeText(plane.cols, plane.rows) +
                    " plane " + std::string(1, "yuv"[p]) + " (expected 8-bit " + sizeText(w, h) +
                    ")");
      }
      for (int row = 0; row < h; ++row) {
        std::memcpy(frame->data[p] + static_cast<ptrdiff_t>(row) * frame->linesize[p],
                    plane.ptr(row), w);
      }
    }
  }

  void convertImage(const Frame& f) {
    const cv::Mat& image = f.image;
    AVPixelFormat format = AV_PIX_FMT_NONE;
    if (image.type() == CV_8UC3) format = AV_PIX_FMT_BGR24;
    if (image.type() == CV_8UC4) format = AV_PIX_FMT_RGBA;
    if (image.type() == CV_8UC1) format = AV_PIX_FMT_GRAY8;
    if (format == AV_PIX_FMT_NONE) {
      throw Error(where() + ": " + frameName(f) + " has an image of OpenCV type " +
                  std::to_string(image.type()) + " (expected CV_8UC3 BGR or CV_8UC4 RGBA)");
    }
    const uint8_t* src[4] = {image.data, nullptr, nullptr, nullptr};
    const int src_stride[4] = {static_cast<int>(image.step), 0, 0, 0};
    scaler.scale({image.cols, image.rows, format, options.width, options.height, encoder->pix_fmt,
                  options.matrix, YuvRange::kFull, options.range},
                 src, src_stride, frame->data, frame->linesize);
  }

  void convertPlanes(const Frame& f) {  // I420 input, RGB encoder (png, lossless ffv1)
    const uint8_t* src[4] = {f.yuv.y.data, f.yuv.u.data, f.yuv.v.data, nullptr};
    const int src_stride[4] = {static_cast<int>(f.yuv.y.step), static_cast<int>(f.yuv.u.step),
                               static_cast<int>(f.yuv.v.step), 0};
    scaler.scale({f.yuv.y.cols, f.yuv.y.rows, AV_PIX_FMT_YUV420P, options.width, options.height,
                  encoder->pix_fmt, f.yuv.matrix, f.yuv.range, YuvRange::kFull},
                 src, src_stride, frame->data, frame->linesize);
  }

  // FFmpeg's loop: send one frame (nullptr flushes), then take packets until EAGAIN / EOF.
  void encode(const AVFrame* input) {
    int ret = avcodec_send_frame(encoder.get(), input);
    if (ret < 0) throw Error(where() + ": " + ff::avError("avcodec_send_frame", path, ret));
    while (true) {
      ret = avcodec_receive_packet(encoder.get(), packet.get());
      if (ret == AVERROR(EAGAIN) || ret == AVERROR_EOF) return;
      if (ret < 0) throw Error(where() + ": " + ff::avError("avcodec_receive_packet", path, ret));
      av_packet_rescale_ts(packet.get(), encoder->time_base, stream->time_base);
      packet->stream_index = stream->index;
      ret = av_interleaved_write_frame(output.get(), packet.get());
      if (ret < 0) {
        throw Error(where() + ": " + ff::avError("av_interleaved_write_frame", path, ret) +
                    " after " + std::to_string(frames_written) + " frames");
      }
    }
  }

  void close() {
    if (closed) return;
    closed = true;
    std::string failure;
    try {
      encode(nullptr);
    } catch (const Error& e) {
      failure = e.what();
    }
    int ret = av_write_trailer(output.get());
    if (ret < 0 && failure.empty())
      failure = where() + ": " + ff::avError("av_write_trailer", path, ret);
    if (!(output->oformat->flags & AVFMT_NOFILE)) {
      ret = avio_closep(&output->pb);
      if (ret < 0 && failure.empty())
        failure = where() + ": " + ff::avError("avio_closep", path, ret);
    }
    output.reset();
    encoder.reset();
    frame.reset();
    if (!failure.empty()) throw Error(failure);
  }

  std::filesystem::path path;
  WriterOptions options;
  OutputKind kind;
  ff::OutputContextPtr output;
  ff::CodecContextPtr encoder;
  AVStream* stream = nullptr;
  ff::FramePtr frame;
  ff::PacketPtr packet;
  ff::Scaler scaler;
  bool created_file = false;
  bool closed = false;
  int64_t last_pts = ff::kUnset;
  int64_t last_pts_us = 0;
  int64_t frames_written = 0;
};

std::unique_ptr<VideoWriter> VideoWriter::open(const std::filesystem::path& path,
                                               const WriterOptions& options) {
  auto impl = std::make_unique<Impl>(path, options);
  impl->open();
  return std::unique_ptr<VideoWriter>(new VideoWriter(std::move(impl)));
}

VideoWriter::VideoWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

VideoWriter::~VideoWriter() {
  try {
    close();
  } catch (const std::exception& e) {
    std::cerr << "lapar: VideoWriter: " << e.what() << "\n";
  }
}

void VideoWriter::write(const Frame& frame) { impl_->write(frame); }
void VideoWriter::close() { impl_->close(); }
int64_t VideoWriter::framesWritten() const { return impl_->frames_written; }
const std::filesystem::path& VideoWriter::path() const { return impl_->path; }

}  // namespace lapar
