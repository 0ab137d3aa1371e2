#pragma once
// The checking vocabulary of lesson.json's parser: a problem list, and typed reads of one JSON
// object's fields that report what is wrong (with its JSON Pointer and what was expected) and
// fall back to a default so that parsing goes on and finds every problem in one pass.
//
// Internal to lesson/ (lesson_parser.cpp and friends); it knows nothing of what the fields mean.

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core/types.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lesson/draw/draw_list.h"
#include "lesson/format/lesson_loader.h"
#include "media/message_text.h"

namespace lapar::lesson_json {

using Json = nlohmann::json;

// Collects the problems of one file.
class Problems {
 public:
  Problems(std::string file, std::vector<LessonProblem>& out) : file_(std::move(file)), out_(out) {}
  void add(const std::string& json_path, const std::string& message);
  // A problem of another file of the lesson (a bands file).
  void addIn(const std::string& file, const std::string& json_path, const std::string& message);

 private:
  std::string file_;
  std::vector<LessonProblem>& out_;
};

// "\"word\"" for messages.
using lapar::inQuotes;
// "a/b" -> "a~1b": a key as one JSON Pointer token.
std::string pointerToken(std::string_view key);
// Edit distance (a swap of neighbours counts one), for "did you mean" hints.
size_t editDistance(std::string_view a, std::string_view b);
// The closest of `choices` to `word` when it is close enough to be a likely typo, else "".
std::string closest(std::string_view word, const std::vector<std::string>& choices);
// "a, b or c"
std::string listOf(const std::vector<std::string>& names);
// `word` is none of `choices`: the hint or the list, e.g. `did you mean "color"?`.
std::string expectedOneOf(std::string_view word, const std::vector<std::string>& choices);
// "#RRGGBB" / "#RRGGBBAA" (hex digits, either case).
std::optional<Color> parseColor(std::string_view text);
// 0.5 -> "0.5", 4.0 -> "4".
std::string numberText(double v);
// A value as JSON, cut to a line's worth, for messages.
std::string shown(const Json& j);
// JSON's name of a value's type for messages: "a string", "an array", ...
std::string typeOf(const Json& j);

enum class Need { kOptional, kRequired };
enum class Bound { kAny, kPositive, kNonNegative, kFraction };

// One JSON object of the document. Construction reports a value that is not an object and every
// key not in `keys`; reads report wrong types, missing required keys and values out of range.
class Fields {
 public:
  Fields(Problems& problems, const Json& j, std::string path, std::vector<std::string> keys,
         std::string what);

  bool isObject() const { return object_; }
  bool has(const std::string& key) const;
  const Json* get(const std::string& key) const;  // nullptr when absent
  std::string pathOf(const std::string& key) const { return path_ + "/" + pointerToken(key); }
  const std::string& path() const { return path_; }
  Problems& problems() const { return problems_; }
  void problem(const std::string& key, const std::string& message) const;
  // A problem with the object itself (its own path).
  void objectProblem(const std::string& message) const;
  // Required key absent: reports it and returns true.
  bool missing(const std::string& key) const;

  std::optional<std::string> string(const std::string& key, Need need,
                                    bool allow_empty = false) const;
  // A short name: letters, digits, '_' and '-'.
  std::optional<std::string> id(const std::string& key, Need need) const;
  std::optional<double> number(const std::string& key, Need need, Bound bound = Bound::kAny) const;
  double number(const std::string& key, double fallback, Bound bound = Bound::kAny) const;
  bool boolean(const std::string& key, bool fallback) const;
  std::optional<cv::Point2d> point(const std::string& key, Need need) const;
  std::optional<std::vector<cv::Point2d>> points(const std::string& key, Need need,
                                                 size_t min_count) const;
  std::optional<cv::Rect2d> rect(const std::string& key, Need need) const;  // [x, y, w, h]
  // [a, b] within [lo, hi]; a <= b unless `wrap`.
  std::optional<std::array<double, 2>> range(const std::string& key, Need need, double lo,
                                             double hi, bool wrap) const;
  Color color(const std::string& key, Color fallback) const;
  // The index of the value in `names`, or nullopt (reported when present but unknown).
  std::optional<size_t> choice(const std::string& key, Need need,
                               const std::vector<std::string>& names) const;
  // An array (reported otherwise); nullptr when absent or not one.
  const Json* array(const std::string& key, Need need) const;

 private:
  Problems& problems_;
  const Json& j_;
  std::string path_;
  std::string what_;
  bool object_;
};

// A number at `path` with its bound checked; nullopt after reporting.
std::optional<double> numberAt(Problems& problems, const Json& j, const std::string& path,
                               Bound bound);
std::optional<cv::Point2d> pointAt(Problems& problems, const Json& j, const std::string& path);

}  // namespace lapar::lesson_json
