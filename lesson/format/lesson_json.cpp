#include "lesson/format/lesson_json.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

namespace lapar::lesson_json {
namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

int hexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string boundText(Bound bound) {
  switch (bound) {
    case Bound::kPositive:
      return "a number > 0";
    case Bound::kNonNegative:
      return "a number >= 0";
    case Bound::kFraction:
      return "a number from 0 to 1";
    default:
      return "a number";
  }
}

bool within(double v, Bound bound) {
  switch (bound) {
    case Bound::kPositive:
      return v > 0;
    case Bound::kNonNegative:
      return v >= 0;
    case Bound::kFraction:
      return v >= 0 && v <= 1;
    default:
      return true;
  }
}

}  // namespace

std::string numberText(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", v);
  return text;
}

std::string shown(const Json& j) {
  std::string s = j.dump(-1, ' ', false, Json::error_handler_t::replace);
  constexpr size_t kMax = 60;  // keep messages to a line
  if (s.size() <= kMax) return s;
  size_t cut = kMax - 3;
  while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) --cut;  // UTF-8
  return s.substr(0, cut) + "...";
  return s;
}

void Problems::add(const std::string& json_path, const std::string& message) {
  out_.push_back({file_, json_path, message});
}

void Problems::addIn(const std::string& file, const std::string& json_path,
                     const std::string& message) {
  out_.push_back({file, json_path, message});
}

std::string pointerToken(std::string_view key) {
  std::string out;
  for (const char c : key) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}

size_t editDistance(std::string_view a, std::string_view b) {
  // Optimal string alignment: insertions, deletions, substitutions and swaps of neighbours
  // ("titel" -> "title") each cost one.
  std::vector<std::vector<size_t>> d(a.size() + 1, std::vector<size_t>(b.size() + 1));
  for (size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    for (size_t j = 1; j <= b.size(); ++j) {
      d[i][j] =
          std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] != b[j - 1])});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[a.size()][b.size()];
}

std::string closest(std::string_view word, const std::vector<std::string>& choices) {
  // Long garbage is no typo, and comparing it costs time (the fuzzer sends megabytes).
  if (word.empty() || word.size() > 64) return "";
  const std::string low = lower(word);
  std::string best;
  // Allowed typos grow with the word: none in one or two letters ("a" is no typo of "b").
  const size_t allowed = word.size() <= 2 ? 0 : word.size() <= 5 ? 1 : word.size() <= 8 ? 2 : 3;
  size_t best_distance = allowed + 1;
  for (const std::string& c : choices) {
    const size_t d = lower(c) == low ? 0 : editDistance(low, lower(c));
    if (d < best_distance) {
      best = c;
      best_distance = d;
    }
  }
  return best;
}

std::string listOf(const std::vector<std::string>& names) {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += i + 1 == names.size() ? " or " : ", ";
    out += names[i];
  }
  return out;
}

std::string expectedOneOf(std::string_view word, const std::vector<std::string>& choices) {
  const std::string hint = closest(word, choices);
  if (!hint.empty()) return "did you mean " + inQuotes(hint) + "?";
  return "expected " + listOf(choices);
}

std::optional<Color> parseColor(std::string_view text) {
  if ((text.size() != 7 && text.size() != 9) || text[0] != '#') return std::nullopt;
  float channels[4] = {1, 1, 1, 1};
  for (size_t i = 1, c = 0; i < text.size(); i += 2, ++c) {
    const int hi = hexDigit(text[i]), lo = hexDigit(text[i + 1]);
    if (hi < 0 || lo < 0) return std::nullopt;
    channels[c] = static_cast<float>(hi * 16 + lo) / 255.0f;
  }
  return Color{channels[0], channels[1], channels[2], channels[3]};
}

std::string typeOf(const Json& j) {
  switch (j.type()) {
    case Json::value_t::object:
      return "an object";
    case Json::value_t::array:
      return "an array";
    case Json::value_t::string:
      return "a string";
    case Json::value_t::boolean:
      return "a boolean";
    case Json::value_t::null:
      return "null";
    default:
      return "a number";
  }
}

std::optional<double> numberAt(Problems& problems, const Json& j, const std::string& path,
                               Bound bound) {
  if (!j.is_number()) {
    problems.add(path, "must be " + boundText(bound) + ", not " + typeOf(j));
    return std::nullopt;
  }
  const double v = j.get<double>();
  if (!std::isfinite(v) || !within(v, bound)) {
    problems.add(path, "must be " + boundText(bound) + ", not " + shown(j));
    return std::nullopt;
  }
  return v;
}

std::optional<cv::Point2d> pointAt(Problems& problems, const Json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 2) {
    problems.add(path, "must be a point [x, y] (two numbers)");
    return std::nullopt;
  }
  const auto x = numberAt(problems, j[0], path + "/0", Bound::kAny);
  const auto y = numberAt(problems, j[1], path + "/1", Bound::kAny);
  if (!x || !y) return std::nullopt;
  return cv::Point2d(*x, *y);
}

Fields::Fields(Problems& problems, const Json& j, std::string path, std::vector<std::string> keys,
               std::string what)
    : problems_(problems),
      j_(j),
      path_(std::move(path)),
      what_(std::move(what)),
      object_(j.is_object()) {
  if (!object_) {
    problems_.add(path_, "must be " + what_ + " (an object), not " + typeOf(j));
    return;
  }
  for (const auto& item : j.items()) {
    if (std::find(keys.begin(), keys.end(), item.key()) != keys.end()) continue;
    problems_.add(pathOf(item.key()), "unknown key " + inQuotes(item.key()) + " in " + what_ +
                                          "; " + expectedOneOf(item.key(), keys));
  }
}

bool Fields::has(const std::string& key) const { return object_ && j_.contains(key); }

const Json* Fields::get(const std::string& key) const {
  if (!object_) return nullptr;
  const auto it = j_.find(key);
  return it == j_.end() ? nullptr : &*it;
}

void Fields::problem(const std::string& key, const std::string& message) const {
  problems_.add(pathOf(key), message);
}

void Fields::objectProblem(const std::string& message) const { problems_.add(path_, message); }

bool Fields::missing(const std::string& key) const {
  if (!object_ || has(key)) return false;
  objectProblem(what_ + " needs " + inQuotes(key));
  return true;
}

std::optional<std::string> Fields::string(const std::string& key, Need need,
                                          bool allow_empty) const {
  if (need == Need::kRequired && missing(key)) return std::nullopt;
  const Json* v = get(key);
  if (!v) return std::nullopt;
  if (!v->is_string()) {
    problem(key, "must be a string, not " + typeOf(*v));
    return std::nullopt;
  }
  std::string s = v->get<std::string>();
  if (s.empty() && !allow_empty) {
    problem(key, "must not be empty");
    return std::nullopt;
  }
  return s;
}

std::optional<std::string> Fields::id(const std::string& key, Need need) const {
  auto s = string(key, need);
  if (!s) return std::nullopt;
  const bool ok = s->size() <= 64 && std::all_of(s->begin(), s->end(), [](char c) {
                    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
                  });
  if (!ok) {
    problem(key, "must be a short name (at most 64 letters, digits, '_' or '-'), not " +
                     shown(*get(key)));
    return std::nullopt;
  }
  return s;
}

std::optional<double> Fields::number(const std::string& key, Need need, Bound bound) const {
  if (need == Need::kRequired && missing(key)) return std::nullopt;
  const Json* v = get(key);
  if (!v) return std::nullopt;
  return numberAt(problems_, *v, pathOf(key), bound);
}

double Fields::number(const std::string& key, double fallback, Bound bound) const {
  return number(key, Need::kOptional, bound).value_or(fallback);
}

bool Fields::boolean(const std::string& key, bool fallback) const {
  const Json* v = get(key);
  if (!v) return fallback;
  if (!v->is_boolean()) {
    problem(key, "must be true or false, not " + typeOf(*v));
    return fallback;
  }
  return v->get<bool>();
}

std::optional<cv::Point2d> Fields::point(const std::string& key, Need need) const {
  if (need == Need::kRequired && missing(key)) return std::nullopt;
  const Json* v = get(key);
  if (!v) return std::nullopt;
  return pointAt(problems_, *v, pathOf(key));
}

std::optional<std::vector<cv::Point2d>> Fields::points(const std::string& key, Need need,
                                                       size_t min_count) const {
  const Json* v = array(key, need);
  if (!v) return std::nullopt;
  if (v->size() < min_count) {
    problem(key, "needs at least " + std::to_string(min_count) + " points, not " +
                     std::to_string(v->size()));
    return std::nullopt;
  }
  std::vector<cv::Point2d> out;
  bool ok = true;
  for (size_t i = 0; i < v->size(); ++i) {
    const auto p = pointAt(problems_, (*v)[i], pathOf(key) + "/" + std::to_string(i));
    if (p) out.push_back(*p);
    ok = ok && p;
  }
  if (!ok) return std::nullopt;
  return out;
}

std::optional<cv::Rect2d> Fields::rect(const std::string& key, Need need) const {
  if (need == Need::kRequired && missing(key)) return std::nullopt;
  const Json* v = get(key);
  if (!v) return std::nullopt;
  const std::string p = pathOf(key);
  if (!v->is_array() || v->size() != 4) {
    problem(key, "must be [x, y, width, height] (four numbers)");
    return std::nullopt;
  }
  const auto x = numberAt(problems_, (*v)[0], p + "/0", Bound::kAny);
  const auto y = numberAt(problems_, (*v)[1], p + "/1", Bound::kAny);
  const auto w = numberAt(problems_, (*v)[2], p + "/2", Bound::kPositive);
  const auto h = numberAt(problems_, (*v)[3], p + "/3", Bound::kPositive);
  if (!x || !y || !w || !h) return std::nullopt;
  return cv::Rect2d(*x, *y, *w, *h);
}

std::optional<std::array<double, 2>> Fields::range(const std::string& key, Need need, double lo,
                                                   double hi, bool wrap) const {
  if (need == Need::kRequired && missing(key)) return std::nullopt;
  const Json* v = get(key);
  if (!v) return std::nullopt;
  const std::string expected = "[low, high] with both from " + numberText(lo) + " to " +
                               numberText(hi) + (wrap ? "" : " and low <= high");
  if (!v->is_array() || v->size() != 2 || !(*v)[0].is_number() || !(*v)[1].is_number()) {
    problem(key, "must be " + expected);
    return std::nullopt;
  }
  const std::array<double, 2> r{(*v)[0].get<double>(), (*v)[1].get<double>()};
  const bool inside = r[0] >= lo && r[0] <= hi && r[1] >= lo && r[1] <= hi;
  if (!inside || (!wrap && r[0] > r[1])) {
    problem(key, "must be " + expected + ", not " + shown(*v));
    return std::nullopt;
  }
  return r;
}

Color Fields::color(const std::string& key, Color fallback) const {
  const Json* v = get(key);
  if (!v) return fallback;
  const auto c = v->is_string() ? parseColor(v->get<std::string>()) : std::nullopt;
  if (!c) {
    problem(key, "must be a colour \"#RRGGBB\" or \"#RRGGBBAA\", not " +
                     (v->is_string() ? shown(*v) : typeOf(*v)));
    return fallback;
  }
  return *c;
}

std::optional<size_t> Fields::choice(const std::string& key, Need need,
                                     const std::vector<std::string>& names) const {
  if (need == Need::kRequired && missing(key)) return std::nullopt;
  const Json* v = get(key);
  if (!v) return std::nullopt;
  if (!v->is_string()) {
    problem(key, "must be one of " + listOf(names) + ", not " + typeOf(*v));
    return std::nullopt;
  }
  const std::string s = v->get<std::string>();
  const auto it = std::find(names.begin(), names.end(), s);
  if (it == names.end()) {
    problem(key, "unknown value " + shown(*v) + "; " + expectedOneOf(s, names));
    return std::nullopt;
  }
  return static_cast<size_t>(it - names.begin());
}

const Json* Fields::array(const std::string& key, Need need) const {
  if (need == Need::kRequired && missing(key)) return nullptr;
  const Json* v = get(key);
  if (!v) return nullptr;
  if (!v->is_array()) {
    problem(key, "must be a list, not " + typeOf(*v));
    return nullptr;
  }
  return v;
}

}  // namespace lapar::lesson_json
