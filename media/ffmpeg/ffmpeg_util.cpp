#include "media/ffmpeg/ffmpeg_util.h"

extern "C" {
#include <libavutil/error.h>
#include <libavutil/log.h>
#include <libavutil/pixdesc.h>
}

#include <cstdarg>
#include <mutex>
#include <new>

#include "media/error.h"
#include "media/media_log.h"

namespace lapar::ff {

namespace {

thread_local LogCapture* t_capture = nullptr;

void logCallback(void* avcl, int level, const char* fmt, va_list args) {
  if (t_capture != nullptr && level <= AV_LOG_ERROR) {
    va_list copy;
    va_copy(copy, args);
    char line[1024];
    int print_prefix = 0;  // no "[mov @ 0x...]" prefix
    av_log_format_line2(avcl, level, fmt, copy, line, sizeof(line), &print_prefix);
    va_end(copy);
    t_capture->append(line);
  }
  av_log_default_callback(avcl, level, fmt, args);
}

}  // namespace

bool isRgb(AVPixelFormat format) {
  const AVPixFmtDescriptor* desc = av_pix_fmt_desc_get(format);
  return desc != nullptr && (desc->flags & (AV_PIX_FMT_FLAG_RGB | AV_PIX_FMT_FLAG_PAL)) != 0;
}

void OutputContextDeleter::operator()(AVFormatContext* c) const {
  if (c->oformat != nullptr && !(c->oformat->flags & AVFMT_NOFILE)) avio_closep(&c->pb);
  avformat_free_context(c);
}

FramePtr allocFrame() {
  FramePtr frame(av_frame_alloc());
  if (!frame) throw std::bad_alloc();
  return frame;
}

PacketPtr allocPacket() {
  PacketPtr packet(av_packet_alloc());
  if (!packet) throw std::bad_alloc();
  return packet;
}

std::string errorText(int code) {
  char text[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, text, sizeof(text));
  return text;
}

std::string avError(const std::string& op, const std::string& path, int code) {
  return op + "(\"" + path + "\"): " + errorText(code);
}

void installLogCallback() {
  static std::once_flag once;
  std::call_once(once, [] { av_log_set_callback(logCallback); });
}

LogCapture::LogCapture() : previous_(t_capture) {
  installLogCallback();
  t_capture = this;
}

LogCapture::~LogCapture() { t_capture = previous_; }

void LogCapture::append(const std::string& line) {
  std::string trimmed = line;
  while (!trimmed.empty() && (trimmed.back() == '\n' || trimmed.back() == ' ')) trimmed.pop_back();
  if (trimmed.empty() || text_.find(trimmed) != std::string::npos) return;
  if (!text_.empty()) text_ += "; ";
  text_ += trimmed;
}

YuvMatrix matrixFromTag(AVColorSpace space, int height) {
  switch (space) {
    case AVCOL_SPC_BT709:
      return YuvMatrix::kBt709;
    case AVCOL_SPC_BT470BG:
    case AVCOL_SPC_SMPTE170M:
    case AVCOL_SPC_SMPTE240M:
    case AVCOL_SPC_FCC:
      return YuvMatrix::kBt601;
    default:  // untagged (and matrices lapar does not model, e.g. BT.2020): what players assume
      return defaultMatrixForHeight(height);
  }
}

YuvRange rangeFromTag(AVColorRange range, AVPixelFormat format) {
  if (range == AVCOL_RANGE_JPEG) return YuvRange::kFull;
  if (format == AV_PIX_FMT_YUVJ420P || format == AV_PIX_FMT_YUVJ422P ||
      format == AV_PIX_FMT_YUVJ444P || format == AV_PIX_FMT_YUVJ440P ||
      format == AV_PIX_FMT_YUVJ411P) {
    return YuvRange::kFull;
  }
  return YuvRange::kLimited;
}

AVColorSpace colorSpaceTag(YuvMatrix matrix) {
  return matrix == YuvMatrix::kBt709 ? AVCOL_SPC_BT709 : AVCOL_SPC_SMPTE170M;
}

AVColorPrimaries colorPrimariesTag(YuvMatrix matrix) {
  return matrix == YuvMatrix::kBt709 ? AVCOL_PRI_BT709 : AVCOL_PRI_SMPTE170M;
}

AVColorTransferCharacteristic colorTransferTag(YuvMatrix matrix) {
  return matrix == YuvMatrix::kBt709 ? AVCOL_TRC_BT709 : AVCOL_TRC_SMPTE170M;
}

AVColorRange colorRangeTag(YuvRange range) {
  return range == YuvRange::kFull ? AVCOL_RANGE_JPEG : AVCOL_RANGE_MPEG;
}

const int* swsCoefficients(YuvMatrix matrix) {
  return sws_getCoefficients(matrix == YuvMatrix::kBt709 ? SWS_CS_ITU709 : SWS_CS_ITU601);
}

AVPixelFormat withoutJpegRange(AVPixelFormat format) {
  switch (format) {
    case AV_PIX_FMT_YUVJ420P:
      return AV_PIX_FMT_YUV420P;
    case AV_PIX_FMT_YUVJ422P:
      return AV_PIX_FMT_YUV422P;
    case AV_PIX_FMT_YUVJ444P:
      return AV_PIX_FMT_YUV444P;
    case AV_PIX_FMT_YUVJ440P:
      return AV_PIX_FMT_YUV440P;
    case AV_PIX_FMT_YUVJ411P:
      return AV_PIX_FMT_YUV411P;
    default:
      return format;
  }
}

void Scaler::scale(const Spec& spec, const uint8_t* const src[], const int src_stride[],
                   uint8_t* const dst[], const int dst_stride[]) {
  if (!context_ || !(spec == spec_)) {
    const AVPixelFormat src_format = withoutJpegRange(spec.src_format);
    const AVPixelFormat dst_format = withoutJpegRange(spec.dst_format);
    // Accurate rounding and interpolated chroma unless speed was asked for (the fast path).
    const int flags =
        spec.fast ? SWS_BILINEAR : SWS_BICUBIC | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INT;
    context_.reset(sws_getContext(spec.src_w, spec.src_h, src_format, spec.dst_w, spec.dst_h,
                                  dst_format, flags, nullptr, nullptr, nullptr));
    if (!context_) {
      throw Error(std::string("sws_getContext: cannot convert ") + av_get_pix_fmt_name(src_format) +
                  " " + std::to_string(spec.src_w) + "x" + std::to_string(spec.src_h) + " to " +
                  av_get_pix_fmt_name(dst_format));
    }
    const int* coefficients = swsCoefficients(spec.matrix);
    const bool src_full = isRgb(src_format) || spec.src_range == YuvRange::kFull;
    const bool dst_full = isRgb(dst_format) || spec.dst_range == YuvRange::kFull;
    sws_setColorspaceDetails(context_.get(), coefficients, src_full, coefficients, dst_full, 0,
                             1 << 16, 1 << 16);
    spec_ = spec;
  }
  sws_scale(context_.get(), src, src_stride, 0, spec.src_h, dst, dst_stride);
}

}  // namespace lapar::ff

namespace lapar {

void setMediaLogLevel(MediaLogLevel level) {
  ff::installLogCallback();
  switch (level) {
    case MediaLogLevel::kQuiet:
      av_log_set_level(AV_LOG_QUIET);
      break;
    case MediaLogLevel::kError:
      av_log_set_level(AV_LOG_ERROR);
      break;
    case MediaLogLevel::kWarning:
      av_log_set_level(AV_LOG_WARNING);
      break;
    case MediaLogLevel::kInfo:
      av_log_set_level(AV_LOG_INFO);
      break;
    case MediaLogLevel::kDebug:
      av_log_set_level(AV_LOG_DEBUG);
      break;
  }
}

}  // namespace lapar
