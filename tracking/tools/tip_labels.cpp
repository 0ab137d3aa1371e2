#include "tracking/tools/tip_labels.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "media/error.h"

namespace lapar {
namespace {

constexpr const char* kHeader = "frame,tool,x_px,y_px";

std::string trimmed(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

struct LabelField {
  std::string text;
  int column;
};

std::vector<LabelField> splitFields(const std::string& line) {
  std::vector<LabelField> fields;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    const size_t end = comma == std::string::npos ? line.size() : comma;
    fields.push_back({trimmed(line.substr(start, end - start)), static_cast<int>(start) + 1});
    if (comma == std::string::npos) return fields;
    start = comma + 1;
  }
}

[[noreturn]] void fail(const std::string& source, int line, int column, const std::string& what) {
  throw Error(source + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + what);
}

double number(const std::string& source, int line, const LabelField& f, const std::string& name) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(f.text.c_str(), &end);
  if (f.text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
    fail(source, line, f.column, name + ": expected a number, got \"" + f.text + "\"");
  return v;
}

}  // namespace

TipLabels parseTipLabels(const std::string& text, const std::string& source) {
  TipLabels labels;
  labels.source = source;
  std::stringstream stream(text);
  std::string raw;
  int line = 0;
  bool header = false;
  std::set<std::pair<int64_t, std::string>> seen;
  while (std::getline(stream, raw)) {
    ++line;
    if (line == 1 && raw.rfind("\xEF\xBB\xBF", 0) == 0) raw.erase(0, 3);
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();
    if (trimmed(raw).empty()) continue;
    const std::vector<LabelField> f = splitFields(raw);
    if (!header) {
      std::string got;
      for (size_t i = 0; i < f.size(); ++i) got += (i ? "," : "") + f[i].text;
      if (got != kHeader)
        fail(source, line, 1,
             std::string("expected the header ") + kHeader + ", got \"" + got + "\"");
      header = true;
      continue;
    }
    if (f.size() != 4)
      fail(source, line, 1, "expected 4 comma-separated fields (" + std::string(kHeader) +
                                "), got " + std::to_string(f.size()));
    const double frame = number(source, line, f[0], "frame");
    if (frame < 0 || frame != std::floor(frame) || frame > 1e12)
      fail(source, line, f[0].column,
           "frame: expected a whole frame index from 0, got \"" + f[0].text + "\"");
    if (f[1].text.empty()) fail(source, line, f[1].column, "tool: missing the tool id");
    TipLabel label{f[1].text, {number(source, line, f[2], "x_px"),
                               number(source, line, f[3], "y_px")}};
    const auto index = static_cast<int64_t>(frame);
    if (!seen.insert({index, label.tool}).second)
      fail(source, line, f[1].column,
           "tool \"" + label.tool + "\" appears twice in frame " + std::to_string(index));
    labels.frames[index].push_back(label);
    ++labels.count;
  }
  if (!header)
    throw Error(source + ": the file is empty; expected the header " + std::string(kHeader));
  if (labels.count == 0) throw Error(source + ": no labels after the header");
  return labels;
}

TipLabels readTipLabels(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw Error(path.string() + ": cannot open the labels (" + std::strerror(errno) + ")");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parseTipLabels(buffer.str(), path.string());
}

FrameRange parseFrameRange(const std::string& option, const std::string& text) {
  FrameRange range;
  if (text.empty()) return range;
  const size_t colon = text.find(':');
  auto parse = [&](const std::string& s, int64_t fallback) {
    if (s.empty()) return fallback;
    char* end = nullptr;
    const long long v = std::strtoll(s.c_str(), &end, 10);
    if (*end != '\0' || v < 0)
      throw UsageError(option + " '" + text + "': expected FIRST:END frame indices (END excluded)");
    return static_cast<int64_t>(v);
  };
  if (colon == std::string::npos)
    throw UsageError(option + " '" + text + "': expected FIRST:END, e.g. 0:200");
  range.first = parse(text.substr(0, colon), 0);
  range.end = parse(text.substr(colon + 1), INT64_MAX);
  if (range.end <= range.first)
    throw UsageError(option + " '" + text + "': END must be after FIRST");
  return range;
}

}  // namespace lapar
