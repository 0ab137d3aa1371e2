#include "media/ffmpeg/camera_source.h"

extern "C" {
#include <libavdevice/avdevice.h>
}

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <mutex>

#include "media/error.h"
#include "media/ffmpeg/frame_converter.h"
#include "media/ffmpeg/stream_decoder.h"
#include "media/message_text.h"

namespace lapar {

namespace {

constexpr std::chrono::milliseconds kCameraOpenTimeout{10000};
constexpr std::chrono::milliseconds kFrameTimeout{5000};
constexpr const char* kPermissionHint = "permission denied (add the user to the \"video\" group)";

std::string failure(const std::string& device, const std::string& reason) {
  return "cannot open camera " + device + ": " + reason;
}

// The reasons a path is not a usable camera, told before FFmpeg gets to it.
void checkDevice(const std::string& device) {
  struct stat status {};
  if (stat(device.c_str(), &status) != 0) {
    const int error = errno;
    if (error == ENOENT || error == ENOTDIR) throw Error(failure(device, "no such device"));
    if (error == EACCES) throw Error(failure(device, kPermissionHint));
    throw Error(failure(device, std::strerror(error)));
  }
  if (!S_ISCHR(status.st_mode)) {
    throw Error(failure(device, "not a character device (V4L2 cameras are /dev/videoN)"));
  }
  if (access(device.c_str(), R_OK | W_OK) != 0 && errno == EACCES) {
    throw Error(failure(device, kPermissionHint));
  }
}

std::string openErrorReason(int code) {
  switch (AVUNERROR(code)) {
    case EBUSY:
      return "device is busy (another program is using it)";
    case EACCES:
    case EPERM:
      return kPermissionHint;
    case ENOENT:
    case ENODEV:
    case ENXIO:
      return "no such device";
    case ENOTTY:
    case EINVAL:
      return "not a V4L2 capture device";
    default:
      return "cannot start capturing";
  }
}

const AVInputFormat* v4l2InputFormat() {
  static std::once_flag once;
  std::call_once(once, [] { avdevice_register_all(); });
  const AVInputFormat* format = av_find_input_format("video4linux2");
  if (format == nullptr) throw Error("this FFmpeg build's libavdevice has no video4linux2 input");
  return format;
}

AVDictionary* captureOptions(const CameraOptions& camera) {
  AVDictionary* options = nullptr;
  if (camera.width > 0 && camera.height > 0) {
    const std::string size = sizeText(camera.width, camera.height);
    av_dict_set(&options, "video_size", size.c_str(), 0);
  }
  if (camera.frame_rate.valid()) {
    const std::string rate =
        std::to_string(camera.frame_rate.num) + "/" + std::to_string(camera.frame_rate.den);
    av_dict_set(&options, "framerate", rate.c_str(), 0);
  }
  if (!camera.input_format.empty()) {
    av_dict_set(&options, "input_format", camera.input_format.c_str(), 0);
  }
  return options;
}

}  // namespace

struct CameraSource::Impl {
  Impl(std::unique_ptr<StreamDecoder> stream_decoder, const SourceOptions& options)
      : decoder(std::move(stream_decoder)),
        info(decoder->describe(options.apply_rotation ? decoder->rotationClockwise() : 0)),
        converter(options, info.rotation_deg, info.matrix, info.range),
        time_base(decoder->stream().time_base) {
    const double fps = info.frame_rate.valid() ? info.frame_rate.toDouble() : 30.0;
    frame_duration_us = std::max<int64_t>(1, std::llround(1e6 / fps));
  }

  // Microseconds since the first captured frame, strictly increasing.
  int64_t ptsUs(const AVFrame& frame) {
    const int64_t ts = frame.best_effort_timestamp;
    int64_t pts_us = last_pts_us == ff::kUnset ? 0 : last_pts_us + frame_duration_us;
    if (ts != AV_NOPTS_VALUE) {
      if (first_ts == ff::kUnset) first_ts = ts;
      pts_us = av_rescale_q(ts - first_ts, time_base, ff::kMicroseconds);
    }
    if (last_pts_us != ff::kUnset && pts_us <= last_pts_us) pts_us = last_pts_us + 1;
    last_pts_us = pts_us;
    return pts_us;
  }

  std::optional<Frame> read() {
    const AVFrame* decoded = decoder->next();
    if (decoded == nullptr) return std::nullopt;
    Frame frame;
    frame.pts_us = ptsUs(*decoded);
    frame.index = next_index++;
    converter.convert(*decoded, frame);
    return frame;
  }

  std::unique_ptr<StreamDecoder> decoder;
  StreamInfo info;
  FrameConverter converter;
  AVRational time_base;
  int64_t frame_duration_us = 33333;
  int64_t first_ts = ff::kUnset;
  int64_t last_pts_us = ff::kUnset;
  int64_t next_index = 0;
};

std::unique_ptr<CameraSource> CameraSource::open(const std::string& device,
                                                 const SourceOptions& options,
                                                 const CameraOptions& camera) {
  checkDevice(device);
  const AVInputFormat* format = v4l2InputFormat();
  AVDictionary* capture = captureOptions(camera);
  OpenedInput input = openInput(device, format, &capture, kCameraOpenTimeout);
  av_dict_free(&capture);
  if (input.error < 0) {
    throw Error(failure(device, openErrorReason(input.error) + " (" +
                                    ff::avError("avformat_open_input", device, input.error) +
                                    (input.log.empty() ? "" : "; " + input.log) + ")"));
  }
  StreamDecoder::Options decoder_options;
  decoder_options.threads = options.threads;
  decoder_options.live = true;
  decoder_options.read_timeout = kFrameTimeout;
  auto decoder = std::make_unique<StreamDecoder>(std::move(input), device, decoder_options);
  return std::unique_ptr<CameraSource>(
      new CameraSource(std::make_unique<Impl>(std::move(decoder), options)));
}

CameraSource::CameraSource(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CameraSource::~CameraSource() = default;

std::optional<Frame> CameraSource::read() { return impl_->read(); }
const StreamInfo& CameraSource::info() const { return impl_->info; }
DecodeStats CameraSource::stats() const { return impl_->decoder->stats(); }

}  // namespace lapar
