// LessonParser's advance triggers: one trigger object or a list of them (any one advances).
#include <algorithm>

#include "lesson/format/lesson_names.h"
#include "lesson/format/lesson_parser.h"
#include "tracking/motion/motion_types.h"

namespace lapar {
namespace {

using lesson_json::Bound;
using lesson_json::Json;
using lesson_json::Need;
namespace names = lesson_names;
using lesson_json::inQuotes;

// Each type's keys, in the order of names::kTriggerTypes.
const std::vector<std::vector<std::string>> kTriggerKeys = {
    {"type", "key"},
    {"type", "after_s"},
    {"type", "target", "tool", "hold_s"},
    {"type", "metric", "tool", "scope", "at_least", "at_most"},
    {"type", "hold_s"},
};

constexpr const char* kBimanual = "bimanual_dexterity";

const std::vector<std::string>& metricKeys() {
  static const std::vector<std::string> kKeys = [] {
    std::vector<std::string> keys;
    for (const Metric m : allMetrics()) keys.push_back(metricKey(m));
    keys.push_back(kBimanual);
    return keys;
  }();
  return kKeys;
}

bool contains(const std::vector<std::string>& list, const std::string& s) {
  return std::find(list.begin(), list.end(), s) != list.end();
}

}  // namespace

std::vector<Trigger> LessonParser::advance(const Fields& step) {
  std::vector<Trigger> out;
  const Json* v = step.get("advance");
  const std::string path = step.pathOf("advance");
  if (!v) {
    out.push_back(KeyTrigger{"space"});
  } else if (v->is_object()) {
    out.push_back(trigger(*v, path));
  } else if (v->is_array()) {
    if (v->empty()) step.problem("advance", "needs at least one trigger (or leave it out: space)");
    for (size_t i = 0; i < v->size(); ++i)
      out.push_back(trigger((*v)[i], path + "/" + std::to_string(i)));
  } else {
    step.problem("advance", "must be a trigger (an object) or a list of triggers, not " +
                                lesson_json::typeOf(*v));
  }
  if (out.empty()) out.push_back(KeyTrigger{"space"});
  return out;
}

Trigger LessonParser::trigger(const Json& j, const std::string& path) {
  const auto type = typeOf(j, path, names::kTriggerTypes, "a trigger");
  if (!type) return KeyTrigger{"space"};
  const Fields f(problems_, j, path, kTriggerKeys[*type],
                 "a " + names::kTriggerTypes[*type] + " trigger");
  switch (*type) {
    case 0: {
      KeyTrigger t{"space"};
      const auto key = f.string("key", Need::kRequired);
      if (key && !contains(lessonKeyNames(), *key)) {
        const std::string hint = lesson_json::closest(*key, lessonKeyNames());
        f.problem("key", "unknown key name " + inQuotes(*key) + "; " +
                             (hint.empty() ? "expected a..z, 0..9, space, enter, tab, backspace, "
                                             "left, right, up, down, page_up, page_down, home, "
                                             "end or f1..f12"
                                           : "did you mean " + inQuotes(hint) + "?"));
      } else if (key) {
        t.key = *key;
      }
      return t;
    }
    case 1:
      return TimeTrigger{f.number("after_s", Need::kRequired, Bound::kPositive).value_or(1)};
    case 2: {
      TipInTargetTrigger t;
      t.target = reference(f, "target", target_ids_, Need::kRequired);
      needInstruments(f, "type", "a tip_in_target trigger");
      if (f.get("tool") && *f.get("tool") != "any")
        t.tool = reference(f, "tool", instrument_ids_, Need::kOptional);
      t.hold_s = f.number("hold_s", 0.0, Bound::kNonNegative);
      return t;
    }
    case 3:
      return metricTrigger(f);
    default:
      needInstruments(f, "type", "an all_out_of_view trigger");
      return AllOutOfViewTrigger{f.number("hold_s", 0.0, Bound::kNonNegative)};
  }
}

MetricTrigger LessonParser::metricTrigger(const Fields& f) {
  MetricTrigger t;
  const auto metric = f.string("metric", Need::kRequired);
  if (metric && !contains(metricKeys(), *metric))
    f.problem("metric", "unknown metric " + inQuotes(*metric) + "; " +
                            lesson_json::expectedOneOf(*metric, metricKeys()));
  else if (metric)
    t.metric = *metric;
  t.scope =
      static_cast<MetricScope>(f.choice("scope", Need::kOptional, names::kScopes).value_or(0));
  t.at_least = f.number("at_least", Need::kOptional);
  t.at_most = f.number("at_most", Need::kOptional);
  if (f.has("at_least") == f.has("at_most"))
    f.objectProblem("a metric trigger needs exactly one of \"at_least\" and \"at_most\"");
  needInstruments(f, "type", "a metric trigger");
  if (t.metric == kBimanual) {
    if (f.has("tool")) f.problem("tool", "bimanual_dexterity is of both hands: leave out \"tool\"");
    if (lesson_.instruments.size() < 2)
      f.problem("metric", "bimanual_dexterity needs two instruments");
    return t;
  }
  t.tool = "dominant";
  if (const auto tool = f.string("tool", Need::kOptional)) {
    if (contains(names::kMetricSubjects, *tool))
      t.tool = *tool;
    else
      t.tool = reference(f, "tool", instrument_ids_, Need::kOptional);
  }
  // The hands the subject needs.
  const bool right = lesson_.dominant_hand == Hand::kRight;
  std::vector<Hand> hands;
  if (t.tool == "dominant" || t.tool == "average")
    hands.push_back(right ? Hand::kRight : Hand::kLeft);
  if (t.tool == "non_dominant" || t.tool == "average")
    hands.push_back(right ? Hand::kLeft : Hand::kRight);
  for (const Hand hand : hands) {
    const bool found = std::any_of(lesson_.instruments.begin(), lesson_.instruments.end(),
                                   [&](const Instrument& i) { return i.hand == hand; });
    if (!found && !lesson_.instruments.empty())
      f.problem(f.has("tool") ? "tool" : "metric",
                inQuotes(t.tool) + " needs an instrument in the " + toString(hand) + " hand");
  }
  return t;
}

}  // namespace lapar
