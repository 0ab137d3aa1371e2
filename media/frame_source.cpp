#include "media/frame_source.h"

#include <sys/stat.h>

#include <cstdio>

#include "media/ffmpeg/camera_source.h"
#include "media/ffmpeg/video_reader.h"
#include "media/image_sequence_reader.h"

namespace lapar {

namespace {

bool isCharacterDevice(const std::string& path) {
  struct stat status {};
  return stat(path.c_str(), &status) == 0 && S_ISCHR(status.st_mode);
}

}  // namespace

std::unique_ptr<FrameSource> openFrameSource(const std::string& spec,
                                             const SourceOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (spec.rfind("/dev/video", 0) == 0 || isCharacterDevice(spec)) {
    return CameraSource::open(spec, options);
  }
  if (fs::is_directory(spec, ec)) return ImageSequenceReader::open(spec, options);
  if (spec.find('%') != std::string::npos && !fs::exists(spec, ec)) {
    return ImageSequenceReader::open(spec, options);
  }
  return VideoReader::open(spec, options);
}

std::string decodeWarning(const std::string& input, const DecodeStats& stats) {
  if (!stats.truncated && stats.damaged_packets == 0 && stats.damaged_frames == 0) return "";
  std::string text = "warning: " + input + (stats.truncated ? ": the input ends early" : ": the input is damaged");
  if (stats.damaged_packets > 0 || stats.damaged_frames > 0)
    text += " (" + std::to_string(stats.damaged_packets) + " damaged packets, " +
            std::to_string(stats.damaged_frames) + " damaged frames)";
  if (stats.last_good_index >= 0) {
    char when[64];
    std::snprintf(when, sizeof(when), "%.3f", stats.last_good_pts_us / 1e6);
    text += "; the last good frame is frame " + std::to_string(stats.last_good_index) + " (" +
            when + " s)";
  } else {
    text += "; no frame was read whole";
  }
  if (!stats.reason.empty()) text += "; reason: " + stats.reason;
  return text + "; rendered as far as it could be read";
}

}  // namespace lapar
