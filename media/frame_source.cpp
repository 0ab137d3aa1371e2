#include "media/frame_source.h"

#include <sys/stat.h>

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

}  // namespace lapar
