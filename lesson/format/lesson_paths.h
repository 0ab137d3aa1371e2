#pragma once
// Where a lesson's media path points, and whether it may: media paths are relative to the lesson
// folder and must stay inside it, after `..` and symbolic links are resolved (a lesson copied to
// another machine must bring everything it uses, and must not read files outside its folder).
// Does NOT decode anything (lesson_loader.h's MediaProbe does).

#include <filesystem>
#include <string>

namespace lapar {

struct ResolvedPath {
  std::filesystem::path path;  // canonical, when `error` is empty
  std::string error;           // what is wrong, e.g. `file "clips/x.mp4" does not exist`
};

// Resolves `src` (as written in lesson.json) against `dir`, which must be canonical.
ResolvedPath resolveLessonPath(const std::filesystem::path& dir, const std::string& src);

// True when `path` is `dir` or below it (both canonical; compared component by component).
bool isInside(const std::filesystem::path& path, const std::filesystem::path& dir);

}  // namespace lapar
