#include "app/report/metrics_output.h"

#include <cstdio>
#include <fstream>

#include "media/error.h"

namespace lapar {
namespace {

using Json = nlohmann::ordered_json;

Json optionalNumber(const std::optional<double>& v, bool integer = false) {
  if (!v) return nullptr;
  if (integer) return static_cast<int64_t>(std::llround(*v));
  return *v;
}

Json toolJson(const ToolMetrics& m) {
  Json j = Json::object();
  for (const Metric metric : allMetrics())
    j[metricKey(metric)] = optionalNumber(m[metric], metric == Metric::kNumberOfMovements);
  if (!m.note.empty()) j["note"] = m.note;
  return j;
}

Json scopeTools(const ScopeMetrics& scope) {
  Json tools = Json::object();
  for (const auto& [id, m] : scope.tools) tools[id] = toolJson(m);
  return tools;
}

Json handsJson(const ScopeMetrics& scope, const HandAssignment& hands) {
  if (!scope.dominant) return nullptr;
  Json dominant = toolJson(*scope.dominant), non_dominant = toolJson(*scope.non_dominant);
  dominant["tool"] = hands.dominant();
  non_dominant["tool"] = hands.nonDominant();
  return Json{{"dominant", dominant}, {"non_dominant", non_dominant},
              {"average", toolJson(*scope.average)}};
}

std::string csvCell(const std::optional<double>& v) {
  if (!v) return "";
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.6g", *v);
  return buffer;
}

std::string csvText(std::string s) {
  for (char& c : s)
    if (c == ',' || c == '\n') c = ';';
  return s;
}

}  // namespace

Json metricsJson(const RunMetrics& run, const std::string& source) {
  Json j;
  j["units"] = toString(run.unit);
  j["tools"] = scopeTools(run.task);
  j["bimanual_dexterity"] = optionalNumber(run.task.bimanual_dexterity);
  Json steps = Json::array();
  for (const ScopeMetrics& s : run.steps) {
    steps.push_back({{"id", s.id},
                     {"t_start_s", s.t_start_s},
                     {"t_end_s", s.t_end_s},
                     {"tools", scopeTools(s)},
                     {"bimanual_dexterity", optionalNumber(s.bimanual_dexterity)},
                     {"hands", handsJson(s, run.hands)}});
  }
  j["steps"] = steps;
  j["hands"] = handsJson(run.task, run.hands);
  if (!run.task.bimanual_note.empty()) j["bimanual_note"] = run.task.bimanual_note;
  Json units = Json::object();
  for (const Metric m : allMetrics()) units[metricKey(m)] = metricUnit(m, run.unit, run.has_depth);
  units["bimanual_dexterity"] = "";
  j["metric_units"] = units;
  const MotionSettings& s = run.settings;
  j["settings"] = {{"filter", "constant-velocity Kalman, forward + RTS backward"},
                   {"process_noise_q", s.process_noise_q},
                   {"measurement_noise_r", s.measurement_noise_r},
                   {"derivatives", "local cubic least squares (Savitzky-Golay) on timestamps"},
                   {"derivative_window_s", s.derivative_window_s},
                   {"idle_speed", run.idle_speed},
                   {"gap_s", s.gap_s},
                   {"dominant", run.hands.dominant()},
                   {"hands", {run.hands.left, run.hands.right}}};
  Json quality = Json::array();
  for (const ToolQuality& q : run.quality)
    quality.push_back({{"tool", q.tool},
                       {"rows", q.rows},
                       {"visible_samples", q.visible_samples},
                       {"duplicates_merged", q.duplicates_merged},
                       {"out_of_order", q.out_of_order},
                       {"gaps", q.gaps},
                       {"longest_gap_s", q.longest_gap_s},
                       {"segments", q.segments},
                       {"short_segments", q.short_segments},
                       {"median_interval_s", q.median_interval_s},
                       {"min_interval_s", q.min_interval_s},
                       {"max_interval_s", q.max_interval_s},
                       {"irregular_intervals", q.irregular_intervals}});
  j["input"] = {{"source", source}, {"tools", quality}, {"notes", run.notes}};
  return j;
}

std::string metricsCsv(const RunMetrics& run) {
  std::string out = "scope,step,tool";
  for (const Metric m : allMetrics()) {
    const std::string unit = metricUnit(m, run.unit, run.has_depth);
    out += "," + metricKey(m) + (unit.empty() ? "" : " (" + unit + ")");
  }
  out += ",bimanual_dexterity,note\n";
  const auto row = [&](const std::string& scope, const ScopeMetrics& s, const std::string& tool,
                       const ToolMetrics& m) {
    out += scope + "," + csvText(scope == "task" ? "" : s.id) + "," + csvText(tool);
    for (const Metric metric : allMetrics()) out += "," + csvCell(m[metric]);
    out += "," + csvCell(s.bimanual_dexterity) + "," + csvText(m.note) + "\n";
  };
  const auto scope = [&](const std::string& kind, const ScopeMetrics& s) {
    for (const auto& [id, m] : s.tools) row(kind, s, id, m);
    if (s.dominant) {
      row(kind, s, "dominant", *s.dominant);
      row(kind, s, "non_dominant", *s.non_dominant);
      row(kind, s, "average", *s.average);
    }
  };
  scope("task", run.task);
  for (const ScopeMetrics& s : run.steps) scope("step", s);
  return out;
}

void writeTextFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw Error(path.string() + ": cannot write the file");
  out << text;
  if (!out) throw Error(path.string() + ": writing failed");
}

}  // namespace lapar
