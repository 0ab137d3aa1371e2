#include "tracking/motion/motion_tracks.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "media/error.h"

namespace lapar {
namespace {

const char* const kTipsHeader = "frame,t_s,tool,x_px,y_px,x_mm,y_mm,z_mm,state,confidence";
const char* const kGenericHeader = "t_s,tool,x,y[,z]";

struct Field {
  std::string text;
  int column = 1;  // 1-based character column where the field starts
};

struct Line {
  int number = 0;
  std::vector<Field> fields;
};

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

std::vector<Line> splitCsv(const std::string& text) {
  std::vector<Line> lines;
  std::stringstream stream(text);
  std::string raw;
  int number = 0;
  while (std::getline(stream, raw)) {
    ++number;
    if (number == 1 && raw.rfind("\xEF\xBB\xBF", 0) == 0) raw.erase(0, 3);
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();
    if (trim(raw).empty()) continue;
    Line line;
    line.number = number;
    size_t start = 0;
    while (true) {
      const size_t comma = raw.find(',', start);
      const size_t end = comma == std::string::npos ? raw.size() : comma;
      line.fields.push_back({trim(raw.substr(start, end - start)), static_cast<int>(start) + 1});
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    lines.push_back(std::move(line));
  }
  return lines;
}

std::string readFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string() + ": cannot open the file (" + std::strerror(errno) + ")");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

// Column lookup by header name, with file:line:column errors.
class Table {
 public:
  Table(const std::string& source, const Line& header, const std::set<std::string>& known,
        const std::string& expected)
      : source_(source) {
    for (size_t i = 0; i < header.fields.size(); ++i) {
      const Field& f = header.fields[i];
      if (!known.count(f.text))
        fail(header.number, f.column,
             "unknown column \"" + f.text + "\"; expected the header " + expected);
      if (index_.count(f.text))
        fail(header.number, f.column, "column \"" + f.text + "\" appears twice");
      index_[f.text] = i;
    }
  }
  bool has(const std::string& name) const { return index_.count(name) > 0; }
  void require(const Line& header, const std::string& name, const std::string& expected) const {
    if (!has(name))
      fail(header.number, 1, "missing column \"" + name + "\"; expected the header " + expected);
  }
  const Field& field(const Line& line, const std::string& name) const {
    static const Field kEmpty;
    const size_t i = index_.at(name);
    if (i >= line.fields.size()) return kEmpty;
    return line.fields[i];
  }
  void checkWidth(const Line& line) const {
    if (line.fields.size() != index_.size())
      fail(line.number, 1,
           "expected " + std::to_string(index_.size()) + " comma-separated fields, got " +
               std::to_string(line.fields.size()));
  }
  std::optional<double> number(const Line& line, const std::string& name) const {
    const Field& f = field(line, name);
    if (f.text.empty()) return std::nullopt;
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(f.text.c_str(), &end);
    if (end == f.text.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
      fail(line.number, f.column, name + ": expected a number, got \"" + f.text + "\"");
    return v;
  }
  double required(const Line& line, const std::string& name, const std::string& why) const {
    const auto v = number(line, name);
    if (!v) fail(line.number, field(line, name).column, name + ": missing (" + why + ")");
    return *v;
  }
  [[noreturn]] void fail(int line, int column, const std::string& what) const {
    throw Error(source_ + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + what);
  }

 private:
  std::string source_;
  std::map<std::string, size_t> index_;
};

ToolTrack& trackOf(TrackSet& set, std::map<std::string, size_t>& index, const std::string& tool) {
  auto [it, added] = index.emplace(tool, set.tools.size());
  if (added) set.tools.push_back({tool, {}});
  return set.tools[it->second];
}

std::string toolName(const Table& table, const Line& line) {
  const Field& f = table.field(line, "tool");
  if (f.text.empty()) table.fail(line.number, f.column, "tool: missing the tool id");
  return f.text;
}

struct TipsRow {
  int line;
  std::string tool;
  double t_s;
  bool visible;
  cv::Point3d px;
  std::optional<cv::Point3d> mm;
};

TrackSet parseTips(const std::vector<Line>& lines, const std::string& source, InputUnits units) {
  if (units == InputUnits::kMetre)
    throw UsageError("--units m is for the generic t_s,tool,x,y[,z] CSV; " + source +
                     " is lapar's tips CSV, whose columns state their units");
  const Table table(source, lines[0],
                    {"frame", "t_s", "tool", "x_px", "y_px", "x_mm", "y_mm", "z_mm", "state",
                     "confidence"},
                    kTipsHeader);
  for (const char* name : {"t_s", "tool", "x_px", "y_px", "state"})
    table.require(lines[0], name, kTipsHeader);
  std::vector<TipsRow> rows;
  for (size_t i = 1; i < lines.size(); ++i) {
    const Line& line = lines[i];
    table.checkWidth(line);
    TipsRow row{line.number, toolName(table, line), table.required(line, "t_s", "time"), false,
                {}, {}};
    const Field& state = table.field(line, "state");
    if (state.text == "visible") row.visible = true;
    else if (state.text != "occluded" && state.text != "out_of_view")
      table.fail(line.number, state.column,
                 "state: expected visible, occluded or out_of_view, got \"" + state.text + "\"");
    if (table.has("frame")) table.number(line, "frame");
    if (table.has("confidence")) table.number(line, "confidence");
    if (row.visible) {
      row.px = {table.required(line, "x_px", "a visible tip has a position"),
                table.required(line, "y_px", "a visible tip has a position"), 0};
      std::optional<double> mm[3];
      int given = 0;
      const char* names[3] = {"x_mm", "y_mm", "z_mm"};
      for (int k = 0; k < 3; ++k) {
        if (table.has(names[k])) mm[k] = table.number(line, names[k]);
        given += mm[k].has_value();
      }
      if (given != 0 && given != 3)
        table.fail(line.number, table.field(line, names[mm[0] ? (mm[1] ? 2 : 1) : 0]).column,
                   "x_mm, y_mm and z_mm are given together or not at all");
      if (given == 3) row.mm = cv::Point3d(*mm[0], *mm[1], *mm[2]);
    }
    rows.push_back(row);
  }

  bool all_mm = false;
  int visible = 0, with_mm = 0;
  for (const TipsRow& r : rows) visible += r.visible, with_mm += r.visible && r.mm.has_value();
  TrackSet set;
  set.source = source;
  if (units == InputUnits::kMillimetre) {
    for (const TipsRow& r : rows)
      if (r.visible && !r.mm)
        table.fail(r.line, 1, "--units mm: this visible row has no x_mm,y_mm,z_mm");
    all_mm = true;
  } else if (units == InputUnits::kAuto) {
    all_mm = visible > 0 && with_mm == visible;
    if (!all_mm && with_mm > 0)
      set.notes.push_back(std::to_string(visible - with_mm) + " of " + std::to_string(visible) +
                          " visible rows have no millimetre coordinates: using pixels");
  }
  set.unit = all_mm ? LengthUnit::kMillimetre : LengthUnit::kPixel;
  set.has_depth = all_mm;
  std::map<std::string, size_t> index;
  for (const TipsRow& r : rows)
    trackOf(set, index, r.tool).samples.push_back({r.t_s, all_mm && r.mm ? *r.mm : r.px,
                                                   r.visible});
  return set;
}

TrackSet parseGeneric(const std::vector<Line>& lines, const std::string& source,
                      InputUnits units) {
  const Table table(source, lines[0], {"t_s", "tool", "x", "y", "z"}, kGenericHeader);
  for (const char* name : {"t_s", "tool", "x", "y"}) table.require(lines[0], name, kGenericHeader);
  if (units == InputUnits::kAuto)
    throw UsageError(source + ": the t_s,tool,x,y[,z] CSV does not say its length unit: give "
                     "--units mm, px or m");
  TrackSet set;
  set.source = source;
  set.has_depth = table.has("z");
  if (set.has_depth && units == InputUnits::kPixel)
    throw UsageError(source + ": a z column needs a metric unit (--units mm or m), not px");
  set.unit = units == InputUnits::kPixel ? LengthUnit::kPixel : LengthUnit::kMillimetre;
  const double scale = units == InputUnits::kMetre ? 1000.0 : 1.0;
  std::map<std::string, size_t> index;
  for (size_t i = 1; i < lines.size(); ++i) {
    const Line& line = lines[i];
    table.checkWidth(line);
    TipSample s;
    const std::string tool = toolName(table, line);
    s.t_s = table.required(line, "t_s", "time");
    const auto x = table.number(line, "x"), y = table.number(line, "y");
    const auto z = set.has_depth ? table.number(line, "z") : std::nullopt;
    s.visible = x.has_value();
    if (x.has_value() != y.has_value() || (set.has_depth && z.has_value() != x.has_value()))
      table.fail(line.number, table.field(line, x ? (y ? "z" : "y") : "x").column,
                 std::string(set.has_depth ? "x, y and z" : "x and y") +
                     " are given together (a detected tip) or all empty (not detected)");
    if (s.visible) s.p = cv::Point3d(*x, *y, z.value_or(0)) * scale;
    trackOf(set, index, tool).samples.push_back(s);
  }
  return set;
}

}  // namespace

InputUnits parseInputUnits(const std::string& text) {
  if (text == "mm") return InputUnits::kMillimetre;
  if (text == "px") return InputUnits::kPixel;
  if (text == "m") return InputUnits::kMetre;
  throw UsageError("--units '" + text + "': expected mm, px or m");
}

TrackSet parseTracksCsv(const std::string& text, const std::string& source, InputUnits units) {
  const std::vector<Line> lines = splitCsv(text);
  if (lines.empty()) throw Error(source + ": the file is empty; expected a CSV header");
  const Line& header = lines[0];
  std::set<std::string> names;
  for (const Field& f : header.fields) names.insert(f.text);
  if (names.count("x_px")) return parseTips(lines, source, units);
  if (names.count("x")) return parseGeneric(lines, source, units);
  throw Error(source + ":" + std::to_string(header.number) +
              ":1: not a tracks header; expected lapar's \"" + kTipsHeader +
              "\" or the generic \"" + kGenericHeader + "\"");
}

TrackSet readTracksCsv(const std::filesystem::path& path, InputUnits units) {
  return parseTracksCsv(readFile(path), path.string(), units);
}

std::vector<StepSpan> parseStepsCsv(const std::string& text, const std::string& source) {
  const char* const kHeader = "step,t_start_s,t_end_s";
  const std::vector<Line> lines = splitCsv(text);
  if (lines.empty()) throw Error(source + ": the file is empty; expected the header " + kHeader);
  const Table table(source, lines[0], {"step", "t_start_s", "t_end_s"}, kHeader);
  for (const char* name : {"step", "t_start_s", "t_end_s"}) table.require(lines[0], name, kHeader);
  std::vector<StepSpan> steps;
  std::set<std::string> ids;
  for (size_t i = 1; i < lines.size(); ++i) {
    const Line& line = lines[i];
    table.checkWidth(line);
    StepSpan step;
    const Field& id = table.field(line, "step");
    if (id.text.empty()) table.fail(line.number, id.column, "step: missing the step id");
    if (!ids.insert(id.text).second)
      table.fail(line.number, id.column, "step: \"" + id.text + "\" appears twice");
    step.id = id.text;
    step.t_start_s = table.required(line, "t_start_s", "the step's start time");
    step.t_end_s = table.required(line, "t_end_s", "the step's end time");
    if (!(step.t_end_s > step.t_start_s))
      table.fail(line.number, table.field(line, "t_end_s").column,
                 "t_end_s: must be after t_start_s");
    steps.push_back(step);
  }
  if (steps.empty()) throw Error(source + ": no steps after the header");
  return steps;
}

std::vector<StepSpan> readStepsCsv(const std::filesystem::path& path) {
  return parseStepsCsv(readFile(path), path.string());
}

}  // namespace lapar
