#include "lesson/format/lesson_loader.h"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <system_error>

#include "lesson/format/lesson_parser.h"

namespace lapar {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

// nlohmann's reason without its "[json.exception.parse_error.101] parse error at ...: " prefix.
std::string reasonOf(const std::string& what) {
  const size_t column = what.find("column ");
  size_t start = what.find(": ", column == std::string::npos ? 0 : column);
  if (start == std::string::npos) start = what.find("] ");
  return start == std::string::npos ? what : what.substr(start + 2);
}

// "line 3, column 7" of the byte where parsing stopped (1-based, as nlohmann counts).
std::string lineAndColumn(const std::string& text, size_t byte) {
  const size_t end = std::min(byte > 0 ? byte - 1 : 0, text.size());
  const size_t line = 1 + std::count(text.begin(), text.begin() + end, '\n');
  const size_t line_start = text.rfind('\n', end == 0 ? 0 : end - 1);
  const size_t column = (line_start == std::string::npos || end == 0) ? end + 1 : end - line_start;
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

LessonLoadResult single(const std::string& message) {
  LessonLoadResult r;
  r.problems.push_back({kLessonFileName, "", message});
  return r;
}

}  // namespace

std::string LessonProblem::toString() const {
  return file + ":" + (json_path.empty() ? "/" : json_path) + ": " + message;
}

LessonError::LessonError(const fs::path& dir, std::vector<LessonProblem> problems)
    : Error([&] {
        std::string text = dir.string() + ": the lesson has " + std::to_string(problems.size()) +
                           (problems.size() == 1 ? " problem:" : " problems:");
        for (const LessonProblem& p : problems) text += "\n  " + p.toString();
        return text;
      }()),
      problems_(std::move(problems)) {}

LessonLoadResult parseLesson(const std::string& text, const fs::path& dir,
                             const MediaProbe& probe) {
  std::error_code ec;
  const fs::path folder = fs::canonical(dir, ec);
  if (ec || !fs::is_directory(folder))
    return single("the lesson folder " + dir.string() + " does not exist");
  Json root;
  try {
    root = Json::parse(text);
  } catch (const Json::parse_error& e) {
    return single("not valid JSON: " + lineAndColumn(text, e.byte) + ": " + reasonOf(e.what()));
  } catch (const Json::exception& e) {
    return single("not valid JSON: " + reasonOf(e.what()));
  }
  LessonLoadResult r;
  Lesson lesson = LessonParser(folder, probe, r.problems).parse(root);
  if (r.problems.empty()) r.lesson = std::move(lesson);
  return r;
}

LessonLoadResult loadLesson(const fs::path& dir, const MediaProbe& probe) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    return single("the lesson folder " + dir.string() + " does not exist");
  const fs::path file = dir / kLessonFileName;
  std::ifstream in(file, std::ios::binary);
  if (!in) return single("cannot read " + file.string() + " (a lesson folder needs one)");
  std::stringstream text;
  text << in.rdbuf();
  return parseLesson(text.str(), dir, probe);
}

}  // namespace lapar
