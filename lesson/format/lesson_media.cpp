// The default MediaProbe (images and videos through FFmpeg, never OpenCV's imgcodecs; glTF
// models by their header; data files by their size) and the loaders that use it. Kept apart
// from the parser so that the fuzz target links no FFmpeg.
#include <array>
#include <fstream>
#include <nlohmann/json.hpp>

#include "lesson/format/lesson_loader.h"
#include "media/ffmpeg/image_io.h"
#include "media/ffmpeg/video_reader.h"

namespace lapar {
namespace {

namespace fs = std::filesystem;

// FFmpeg's reason, without the absolute path the message already names as `src`.
std::string reasonOf(const Error& e, const fs::path& path) {
  std::string text = e.what();
  for (const std::string& prefix :
       {"cannot open video \"" + path.string() + "\": ", path.string() + ": "})
    if (text.rfind(prefix, 0) == 0) text = text.substr(prefix.size());
  return text;
}

MediaInfo probeImage(const fs::path& path) {
  try {
    const cv::Mat image = readImage(path);
    return {image.size(), -1};
  } catch (const Error& e) {
    throw Error("cannot be decoded as an image (" + reasonOf(e, path) + ")");
  }
}

// The first frame must decode, and so must the end: a truncated file (a copy cut short) opens
// and starts well, then stops early.
MediaInfo probeVideo(const fs::path& path) {
  SourceOptions options;
  options.threads = 1;
  std::unique_ptr<VideoReader> reader;
  try {
    reader = VideoReader::open(path, options);
    if (!reader->read()) throw Error("no frame could be decoded");
  } catch (const Error& e) {
    throw Error("cannot be decoded as a video (" + reasonOf(e, path) + ")");
  }
  const StreamInfo info = reader->info();
  try {
    if (info.duration_us > 0) reader->seek(std::max<int64_t>(0, info.duration_us - 500'000));
    while (reader->read()) {
    }
  } catch (const Error& e) {
    throw Error("is damaged: " + reasonOf(e, path));
  }
  const DecodeStats stats = reader->stats();
  if (stats.truncated) throw Error("is truncated: it ends before its last frame");
  if (stats.damaged_packets > 0)
    throw Error("is damaged: " + std::to_string(stats.damaged_packets) +
                " packets could not be decoded");
  return {{info.width, info.height}, info.duration_us};
}

MediaInfo probeModel(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (path.extension() == ".glb" || path.extension() == ".GLB") {
    std::array<char, 4> magic{};
    in.read(magic.data(), magic.size());
    if (in.gcount() != 4 || std::string(magic.data(), 4) != "glTF")
      throw Error("is not a binary glTF model (no \"glTF\" header)");
    return {};
  }
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("asset"))
    throw Error("is not a glTF model (a JSON object with \"asset\")");
  return {};
}

class DefaultMediaProbe final : public MediaProbe {
 public:
  MediaInfo probe(const fs::path& path, MediaKind kind) const override {
    switch (kind) {
      case MediaKind::kImage:
        return probeImage(path);
      case MediaKind::kVideo:
        return probeVideo(path);
      case MediaKind::kModel3d:
        return probeModel(path);
      case MediaKind::kDataFile:
        break;
    }
    std::error_code ec;
    if (fs::file_size(path, ec) == 0 || ec) throw Error("is empty");
    return {};
  }
};

}  // namespace

const MediaProbe& defaultMediaProbe() {
  static const DefaultMediaProbe kProbe;
  return kProbe;
}

LessonLoadResult loadLesson(const fs::path& dir) { return loadLesson(dir, defaultMediaProbe()); }

Lesson readLesson(const fs::path& dir) {
  LessonLoadResult r = loadLesson(dir);
  if (!r.ok()) throw LessonError(dir, std::move(r.problems));
  return std::move(*r.lesson);
}

}  // namespace lapar
