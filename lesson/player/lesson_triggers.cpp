#include "lesson/player/lesson_triggers.h"

#include <algorithm>
#include <sstream>

#include "lesson/player/lesson_placement.h"

namespace lapar {
namespace {

std::string seconds(double s) {
  std::ostringstream out;
  out << s << " s";
  return out.str();
}

const ToolState* findTool(const SceneState& scene, const std::string& id) {
  for (const ToolState& t : scene.tools)
    if (t.id == id) return &t;
  return nullptr;
}

// The tool ids a trigger watches: one, or (empty) every instrument of the lesson.
std::vector<std::string> watchedTools(const std::string& tool, const Lesson& lesson,
                                      const SceneState& scene) {
  if (!tool.empty() && tool != "any") return {tool};
  std::vector<std::string> ids;
  for (const Instrument& i : lesson.instruments) ids.push_back(i.id);
  if (ids.empty())
    for (const ToolState& t : scene.tools) ids.push_back(t.id);
  return ids;
}

// The first watched tool whose tip is in the target, or "".
std::string toolInTarget(const TipInTargetTrigger& trigger, const TriggerContext& c) {
  const LessonTarget* target = c.lesson.findTarget(trigger.target);
  if (!target) return "";
  const auto outline = targetInFrame(*target, c.scene, c.lesson.referenceSize(), c.frame);
  if (!outline) return "";
  for (const std::string& id : watchedTools(trigger.tool, c.lesson, c.scene)) {
    const ToolState* tool = findTool(c.scene, id);
    if (tool && tool->visibility == ToolVisibility::kVisible && insidePolygon(*outline, tool->tip_px))
      return id;
  }
  return "";
}

std::optional<double> toolValue(const ToolMetrics& m, const std::string& key) {
  const auto metric = metricFromKey(key);
  if (!metric) return std::nullopt;
  return m[*metric];
}

}  // namespace

std::optional<double> liveMetricValue(const MetricTrigger& trigger, const Lesson& lesson,
                                      const LiveMetrics& live) {
  const bool step = trigger.scope == MetricScope::kStep;
  if (trigger.metric == "bimanual_dexterity")
    return step ? live.step_bimanual_dexterity : live.bimanual_dexterity;
  auto metricsOf = [&](const std::string& id) -> const ToolMetrics* {
    const LiveToolMetrics* t = live.tool(id);
    return t ? (step ? &t->step : &t->task) : nullptr;
  };
  auto handTool = [&](Hand hand) -> std::string {
    for (const Instrument& i : lesson.instruments)
      if (i.hand == hand) return i.id;
    return "";
  };
  const Hand dominant = lesson.dominant_hand;
  const Hand other = dominant == Hand::kRight ? Hand::kLeft : Hand::kRight;
  const std::string tool = trigger.tool.empty() ? "dominant" : trigger.tool;
  if (tool == "average") {
    const ToolMetrics* a = metricsOf(handTool(dominant));
    const ToolMetrics* b = metricsOf(handTool(other));
    if (!a || !b) return std::nullopt;
    return toolValue(averageOf(*a, *b), trigger.metric);
  }
  const std::string id = tool == "dominant"       ? handTool(dominant)
                         : tool == "non_dominant" ? handTool(other)
                                                  : tool;
  const ToolMetrics* m = metricsOf(id);
  return m ? toolValue(*m, trigger.metric) : std::nullopt;
}

bool allOutOfView(const Lesson& lesson, const SceneState& scene) {
  for (const std::string& id : watchedTools("", lesson, scene)) {
    const ToolState* tool = findTool(scene, id);
    if (tool && tool->visibility != ToolVisibility::kOutOfView) return false;
  }
  return true;
}

StepTriggers::StepTriggers(const LessonStep& step)
    : step_(&step), since_s_(step.advance.size()) {}

bool StepTriggers::holds(size_t i, bool condition, double hold_s, double step_s) {
  if (!condition) {
    since_s_[i].reset();
    return false;
  }
  if (!since_s_[i]) since_s_[i] = step_s;
  return step_s - *since_s_[i] >= hold_s;
}

std::optional<std::string> StepTriggers::check(const TriggerContext& c) {
  for (size_t i = 0; i < step_->advance.size(); ++i) {
    const Trigger& trigger = step_->advance[i];
    if (const auto* key = std::get_if<KeyTrigger>(&trigger)) {
      if (std::find(c.keys.begin(), c.keys.end(), key->key) != c.keys.end())
        return "key " + key->key;
    } else if (const auto* time = std::get_if<TimeTrigger>(&trigger)) {
      if (c.step_s >= time->after_s) return "time " + seconds(time->after_s);
    } else if (const auto* tip = std::get_if<TipInTargetTrigger>(&trigger)) {
      const std::string tool = toolInTarget(*tip, c);
      if (holds(i, !tool.empty(), tip->hold_s, c.step_s))
        return "tip " + tool + " in target " + tip->target + " for " + seconds(tip->hold_s);
    } else if (const auto* metric = std::get_if<MetricTrigger>(&trigger)) {
      const auto v = liveMetricValue(*metric, c.lesson, c.live);
      if (v && ((metric->at_least && *v >= *metric->at_least) ||
                (metric->at_most && *v <= *metric->at_most)))
        return "metric " + metric->metric;
    } else if (const auto* out = std::get_if<AllOutOfViewTrigger>(&trigger)) {
      if (holds(i, allOutOfView(c.lesson, c.scene), out->hold_s, c.step_s))
        return "all instruments out of view for " + seconds(out->hold_s);
    }
  }
  return std::nullopt;
}

}  // namespace lapar
