#pragma once
// Reading a lesson folder: parse lesson.json, validate everything (keys, types, values, ids and
// references, paths, that every medium decodes) and return either the Lesson or every problem
// found, each with its file, JSON Pointer and what was expected:
//
//   lesson.json:/steps/2/overlays/0/src: file "clips/x.mp4" does not exist
//
// Expected usage:
//   const LessonLoadResult r = loadLesson(dir);
//   if (!r.ok()) for (const auto& p : r.problems) std::puts(p.toString().c_str());
//   const Lesson lesson = readLesson(dir);  // or: throws LessonError listing them all
//
// Nothing half-valid is returned: a lesson with any problem yields no Lesson. Does NOT play
// anything. Media are decoded through a MediaProbe: the default one uses FFmpeg
// (media/ffmpeg/image_io.h, media/ffmpeg/video_reader.h); tests and the fuzz target pass their own.

#include <cstdint>
#include <filesystem>
#include <opencv2/core/types.hpp>
#include <optional>
#include <string>
#include <vector>

#include "lesson/format/lesson.h"
#include "media/error.h"

namespace lapar {

constexpr const char* kLessonFileName = "lesson.json";

struct LessonProblem {
  std::string file;              // relative to the lesson folder: "lesson.json", "bands.json"
  std::string json_path;         // JSON Pointer; "" = the whole document (printed as "/")
  std::string message;           // what is wrong and what was expected
  std::string toString() const;  // "lesson.json:/steps/2/title: must be a string, not number"
};

struct LessonLoadResult {
  std::optional<Lesson> lesson;  // set only when there is no problem
  std::vector<LessonProblem> problems;
  bool ok() const { return lesson.has_value(); }
};

// Every problem of one lesson, one per line after a first line naming the folder.
class LessonError : public Error {
 public:
  LessonError(const std::filesystem::path& dir, std::vector<LessonProblem> problems);
  const std::vector<LessonProblem>& problems() const { return problems_; }

 private:
  std::vector<LessonProblem> problems_;
};

enum class MediaKind { kImage, kVideo, kModel3d, kDataFile };

struct MediaInfo {
  cv::Size size;             // images and videos
  int64_t duration_us = -1;  // videos, when known
};

// Checks that a file of the lesson decodes as `kind`. Paths are already checked to exist and to
// lie inside the folder.
class MediaProbe {
 public:
  virtual ~MediaProbe() = default;
  // Throws lapar::Error saying why the file is not a usable `kind`.
  virtual MediaInfo probe(const std::filesystem::path& path, MediaKind kind) const = 0;
};

// FFmpeg for images and videos (the first frame must decode, and so must the last for videos,
// which catches truncated files), glTF headers for models, non-empty for data files.
const MediaProbe& defaultMediaProbe();

// Reads `dir`/lesson.json.
LessonLoadResult loadLesson(const std::filesystem::path& dir);
LessonLoadResult loadLesson(const std::filesystem::path& dir, const MediaProbe& probe);
// Validates `text` as the lesson.json of `dir` (whose media it checks).
LessonLoadResult parseLesson(const std::string& text, const std::filesystem::path& dir,
                             const MediaProbe& probe);
// loadLesson, throwing LessonError on any problem.
Lesson readLesson(const std::filesystem::path& dir);

}  // namespace lapar
