#pragma once
// Lesson folders for tests: the worked example of docs/LESSONS.md (tests/lesson/data/example)
// with tiny media made on the spot (PNG and MP4 through lapar's own writers, a minimal GLB),
// and a fake MediaProbe for tests that need files to exist but not to decode.
// Header-only: the lesson unit tests and the app integration tests both include it.

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <sstream>
#include <string>

#include "lesson/format/lesson_loader.h"
#include "media/ffmpeg/image_io.h"
#include "media/ffmpeg/video_writer.h"
#include "tests/support/test_support.h"

namespace lapar::test {

inline const cv::Size kExampleReferenceSize{640, 360};

inline std::filesystem::path exampleSourceDir() {
  return sourceDir() / "tests" / "lesson" / "data" / "example";
}

inline nlohmann::json exampleJson() {
  return nlohmann::json::parse(readText(exampleSourceDir() / "lesson.json"));
}

// A picture with some structure (gradients and a disc), so codecs have something to code.
inline cv::Mat testPicture(cv::Size size, int seed) {
  cv::Mat image(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      image.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uint8_t>((x * 3 + seed * 40) & 255),
                                            static_cast<uint8_t>((y * 5 + seed * 15) & 255),
                                            static_cast<uint8_t>((x + y + seed * 70) & 255));
  return image;
}

inline void writeTestImage(const std::filesystem::path& path, cv::Size size, int seed = 0) {
  std::filesystem::create_directories(path.parent_path());
  writePng(path, testPicture(size, seed));
}

inline void writeTestClip(const std::filesystem::path& path, cv::Size size, int frames,
                          int fps = 10) {
  std::filesystem::create_directories(path.parent_path());
  WriterOptions options;
  options.width = size.width;
  options.height = size.height;
  options.frame_rate = {fps, 1};
  options.preset = "ultrafast";
  options.threads = 1;
  auto writer = VideoWriter::open(path, options);
  for (int i = 0; i < frames; ++i) {
    Frame frame;
    frame.image = testPicture(size, i);
    frame.index = i;
    frame.pts_us = static_cast<int64_t>(i) * 1'000'000 / fps;
    writer->write(frame);
  }
  writer->close();
}

// The smallest valid binary glTF: a header and one JSON chunk naming the asset version.
inline void writeTestGlb(const std::filesystem::path& path) {
  std::string json = R"({"asset":{"version":"2.0"}})";
  while (json.size() % 4) json += ' ';
  auto u32 = [](uint32_t v) {
    return std::string{static_cast<char>(v & 255), static_cast<char>((v >> 8) & 255),
                       static_cast<char>((v >> 16) & 255), static_cast<char>((v >> 24) & 255)};
  };
  const auto total = static_cast<uint32_t>(12 + 8 + json.size());
  writeText(path,
            "glTF" + u32(2) + u32(total) + u32(static_cast<uint32_t>(json.size())) + "JSON" + json);
}

// The example's media, made small.
inline void writeExampleMedia(const std::filesystem::path& dir) {
  writeTestImage(dir / "reference.png", kExampleReferenceSize);
  writeTestClip(dir / "clips" / "demo.mp4", {64, 36}, 10);
  writeTestImage(dir / "images" / "scissors.png", {32, 32}, 3);
  writeTestGlb(dir / "models" / "scissors.glb");
  std::filesystem::copy_file(exampleSourceDir() / "bands.json", dir / "bands.json",
                             std::filesystem::copy_options::overwrite_existing);
}

// The worked example in the given folder: lesson.json (as given, or the example's) and its media.
inline std::filesystem::path writeExampleLessonIn(const std::filesystem::path& dir,
                                                  const nlohmann::json& lesson = exampleJson()) {
  writeExampleMedia(dir);
  writeText(dir / "lesson.json", lesson.dump(2));
  return dir;
}
// ... in a fresh folder named after the test.
inline std::filesystem::path writeExampleLesson(const std::string& name,
                                                const nlohmann::json& lesson = exampleJson()) {
  return writeExampleLessonIn(scratchDir(name), lesson);
}

// Accepts every file as a 640x360 picture / 4 s video, so problem tests need only empty files.
class FakeProbe final : public MediaProbe {
 public:
  MediaInfo probe(const std::filesystem::path&, MediaKind kind) const override {
    return {kExampleReferenceSize, kind == MediaKind::kVideo ? 4'000'000 : -1};
  }
};

// The example's media as empty files (for FakeProbe).
inline std::filesystem::path writeEmptyExampleMedia(const std::string& name) {
  const std::filesystem::path dir = scratchDir(name);
  for (const char* file :
       {"reference.png", "clips/demo.mp4", "images/scissors.png", "models/scissors.glb"})
    writeText(dir / file, "");
  std::filesystem::copy_file(exampleSourceDir() / "bands.json", dir / "bands.json");
  return dir;
}

}  // namespace lapar::test
