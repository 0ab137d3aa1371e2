#include "lesson/format/lesson_parser.h"

#include <algorithm>

#include "lesson/format/anchor_file.h"
#include "lesson/format/lesson_names.h"
#include "lesson/format/lesson_paths.h"

namespace lapar {
namespace {

using lesson_json::Bound;
using lesson_json::Need;
namespace names = lesson_names;
using lesson_json::inQuotes;

std::string at(const std::string& path, size_t i) { return path + "/" + std::to_string(i); }

const std::vector<std::string> kTopKeys = {
    "$schema",         "lapar_lesson", "title",   "description", "level",
    "reference_image", "anchors",      "targets", "instruments", "dominant_hand",
    "reference_bands", "overlays",     "steps"};
const std::vector<std::string> kTargetKeys = {"id", "anchor", "point", "radius", "rect", "polygon"};
const std::vector<std::string> kInstrumentKeys = {"id", "hand", "detector"};
const std::vector<std::string> kStepKeys = {"id", "title", "instructions", "overlays", "advance"};

// "a/b: what" out of a lapar::Error "<source>: a/b: what" (reference_bands.cpp's format).
LessonProblem bandsProblem(const std::string& file, const std::string& prefix,
                           const std::string& source, const std::string& error) {
  std::string rest = error.rfind(source + ": ", 0) == 0 ? error.substr(source.size() + 2) : error;
  if (rest.rfind('/', 0) == 0) {
    const size_t colon = rest.find(": ");
    if (colon != std::string::npos) {
      const std::string path = rest.substr(0, colon) == "/" ? "" : rest.substr(0, colon);
      return {file, prefix + path, rest.substr(colon + 2)};
    }
  }
  return {file, prefix, rest};
}

}  // namespace

LessonParser::LessonParser(const std::filesystem::path& dir, const MediaProbe& probe,
                           std::vector<LessonProblem>& problems)
    : dir_(dir), probe_(probe), problems_(kLessonFileName, problems) {
  lesson_.dir = dir;
}

Lesson LessonParser::parse(const Json& root) {
  if (!version(root)) return lesson_;
  const Fields f(problems_, root, "", kTopKeys, "a lesson");
  if (!f.isObject()) return lesson_;
  header(f);
  anchors(f);
  targets(f);
  instruments(f);
  dominantHand(f);
  lesson_.overlays = overlays(f);
  steps(f);
  referenceBands(f);
  return lesson_;
}

// Read before anything else: a file of another version is not checked against this one's keys.
bool LessonParser::version(const Json& root) {
  const std::string expected = std::to_string(kLessonFormatVersion);
  if (!root.is_object()) return true;  // reported as the lesson's shape
  const auto v = root.find("lapar_lesson");
  if (v == root.end()) {
    problems_.add("", "needs \"lapar_lesson\": " + expected + " (the format's version)");
    return true;  // most likely a version 1 lesson: check the rest as one
  }
  if (!v->is_number_integer()) {
    problems_.add("/lapar_lesson", "must be the format's version, the integer " + expected +
                                       ", not " + lesson_json::shown(*v));
    return false;
  }
  if (v->get<int64_t>() != kLessonFormatVersion) {
    problems_.add("/lapar_lesson", "unsupported version " + lesson_json::shown(*v) +
                                       ": this lapar reads version " + expected);
    return false;  // another version's keys may mean other things
  }
  return true;
}

void LessonParser::header(const Fields& f) {
  lesson_.title = f.string("title", Need::kRequired).value_or("");
  lesson_.description = f.string("description", Need::kOptional, true).value_or("");
  if (const auto level = f.choice("level", Need::kOptional, names::kLevels))
    lesson_.level = static_cast<LessonLevel>(*level);
  lesson_.reference_image = media(f, "reference_image", MediaKind::kImage);
}

void LessonParser::anchors(const Fields& f) {
  const Json* list = f.array("anchors", Need::kOptional);
  if (!list) return;
  const cv::Size frame = lesson_.referenceSize();
  for (size_t i = 0; i < list->size(); ++i) {
    const std::string path = at(f.pathOf("anchors"), i);
    auto spec = parseAnchorSpec(
        (*list)[i], path, [&](const std::string& p, const std::string& m) { problems_.add(p, m); });
    const Json id = (*list)[i].is_object() ? (*list)[i].value("id", Json()) : Json();
    // Defined even when its region is wrong, so that its users are not reported as well.
    if (id.is_string() && !id.get<std::string>().empty())
      define(anchor_ids_, id.get<std::string>(), path + "/id");
    if (!spec) continue;
    if (!frame.empty()) {
      const std::string outside = anchorFrameProblem(*spec, frame);
      if (!outside.empty()) problems_.add(path, outside);
    }
    lesson_.anchors.push_back(std::move(*spec));
  }
}

void LessonParser::targets(const Fields& f) {
  const Json* list = f.array("targets", Need::kOptional);
  if (!list) return;
  for (size_t i = 0; i < list->size(); ++i)
    lesson_.targets.push_back(target((*list)[i], at(f.pathOf("targets"), i)));
}

LessonTarget LessonParser::target(const Json& j, const std::string& path) {
  const Fields f(problems_, j, path, kTargetKeys, "a target");
  LessonTarget t;
  if (!f.isObject()) return t;
  if (const auto id = f.id("id", Need::kRequired)) {
    t.id = *id;
    define(target_ids_, t.id, f.pathOf("id"));
  }
  t.anchor = reference(f, "anchor", anchor_ids_, Need::kOptional);
  const auto region = parseAnchorRegion(
      j, path, [&](const std::string& p, const std::string& m) { problems_.add(p, m); });
  if (!region) return t;
  t.region = *region;
  const cv::Size frame = lesson_.referenceSize();
  const cv::Rect2d inside(-0.5, -0.5, frame.width, frame.height);
  if (!frame.empty() && !inside.contains(t.region.point))
    f.objectProblem("target '" + t.id + "' lies outside the " + std::to_string(frame.width) + "x" +
                    std::to_string(frame.height) + " reference frame");
  return t;
}

void LessonParser::instruments(const Fields& f) {
  const Json* list = f.array("instruments", Need::kOptional);
  if (!list) return;
  std::map<Hand, std::string> hands;  // hand -> where it was first used
  for (size_t i = 0; i < list->size(); ++i) {
    const std::string path = at(f.pathOf("instruments"), i);
    Instrument instrument = this->instrument((*list)[i], path);
    if (instrument.id.empty()) continue;
    const auto [it, fresh] = hands.emplace(instrument.hand, path);
    if (!fresh)
      problems_.add(path + "/hand", "hand \"" + toString(instrument.hand) +
                                        "\" already has an instrument (" + it->second + ")");
    lesson_.instruments.push_back(std::move(instrument));
  }
}

Instrument LessonParser::instrument(const Json& j, const std::string& path) {
  const Fields f(problems_, j, path, kInstrumentKeys, "an instrument");
  Instrument instrument;
  if (!f.isObject()) return instrument;
  if (const auto id = f.id("id", Need::kRequired)) {
    if (std::find(names::kMetricSubjects.begin(), names::kMetricSubjects.end(), *id) !=
            names::kMetricSubjects.end() ||
        *id == "any") {
      f.problem("id", inQuotes(*id) +
                          " is a reserved word (metric triggers use it); choose "
                          "another id");
    } else {
      instrument.id = *id;
      define(instrument_ids_, instrument.id, f.pathOf("id"));
    }
  }
  if (const auto hand = f.choice("hand", Need::kRequired, names::kHands))
    instrument.hand = static_cast<Hand>(*hand);
  if (f.has("detector")) instrument.detector = detector(f);
  return instrument;
}

std::optional<DetectorSettings> LessonParser::detector(const Fields& parent) {
  const Json& j = *parent.get("detector");
  const std::string path = parent.pathOf("detector");
  const auto type = typeOf(j, path, names::kDetectors, "a detector");
  if (!type) return std::nullopt;
  if (*type == 0) {
    const Fields f(problems_, j, path,
                   {"type", "hue_deg", "saturation", "min_value", "min_area_px",
                    "tip_offset_widths", "width_mm"},
                   "a marker detector");
    MarkerDetectorSettings d;
    d.hue_deg = f.range("hue_deg", Need::kRequired, 0, 360, true).value_or(d.hue_deg);
    d.saturation = f.range("saturation", Need::kOptional, 0, 1, false);
    d.min_value = f.number("min_value", Need::kOptional, Bound::kFraction);
    d.min_area_px = f.number("min_area_px", Need::kOptional, Bound::kNonNegative);
    d.tip_offset_widths = f.number("tip_offset_widths", Need::kOptional, Bound::kAny);
    d.width_mm = f.number("width_mm", Need::kOptional, Bound::kPositive);
    return d;
  }
  if (*type == 1) {
    const Fields f(problems_, j, path, {"type", "max_saturation", "min_length_px"},
                   "a shaft detector");
    ShaftDetectorSettings d;
    d.max_saturation = f.number("max_saturation", Need::kOptional, Bound::kFraction);
    d.min_length_px = f.number("min_length_px", Need::kOptional, Bound::kPositive);
    return d;
  }
  const Fields f(problems_, j, path, {"type", "src"}, "a model detector");
  return ModelDetectorSettings{media(f, "src", MediaKind::kDataFile)};
}

void LessonParser::dominantHand(const Fields& f) {
  const auto hand = f.choice("dominant_hand", Need::kOptional, names::kHands);
  if (!hand) return;
  lesson_.dominant_hand = static_cast<Hand>(*hand);
  if (!lesson_.instruments.empty() && !lesson_.dominantInstrument())
    f.problem("dominant_hand", "no instrument is in the " + names::kHands[*hand] + " hand");
}

void LessonParser::referenceBands(const Fields& f) {
  const Json* v = f.get("reference_bands");
  if (!v) return;
  const std::string path = f.pathOf("reference_bands");
  if (v->is_string()) {
    const ResolvedPath file = resolveLessonPath(dir_, v->get<std::string>());
    if (!file.error.empty()) return problems_.add(path, file.error);
    try {
      lesson_.reference_bands = readReferenceBands(file.path);
    } catch (const Error& e) {
      const LessonProblem p = bandsProblem(v->get<std::string>(), "", file.path.string(), e.what());
      problems_.addIn(p.file, p.json_path, p.message);
    }
  } else if (v->is_object()) {
    try {
      lesson_.reference_bands = parseReferenceBands(v->dump(), kLessonFileName);
    } catch (const Error& e) {
      const LessonProblem p = bandsProblem(kLessonFileName, path, kLessonFileName, e.what());
      problems_.add(p.json_path, p.message);
    }
  } else {
    return f.problem("reference_bands", "must be a bands file's name or a bands object, not " +
                                            lesson_json::typeOf(*v));
  }
  checkBandSteps();
}

void LessonParser::checkBandSteps() {
  if (!lesson_.reference_bands) return;
  for (const auto& [step, unused] : lesson_.reference_bands->steps)
    if (!step_ids_.where.count(step))
      problems_.add("/reference_bands", "bands for step " + inQuotes(step) +
                                            ", which the lesson does not have; " +
                                            lesson_json::expectedOneOf(step, step_ids_.order));
}

void LessonParser::steps(const Fields& f) {
  const Json* list = f.array("steps", Need::kRequired);
  if (!list) return;
  if (list->empty()) return f.problem("steps", "needs at least one step");
  for (size_t i = 0; i < list->size(); ++i)
    lesson_.steps.push_back(step((*list)[i], at(f.pathOf("steps"), i)));
}

LessonStep LessonParser::step(const Json& j, const std::string& path) {
  const Fields f(problems_, j, path, kStepKeys, "a step");
  LessonStep s;
  if (!f.isObject()) return s;
  if (const auto id = f.id("id", Need::kRequired)) {
    s.id = *id;
    define(step_ids_, s.id, f.pathOf("id"));
  }
  s.title = f.string("title", Need::kRequired).value_or("");
  s.instructions = f.string("instructions", Need::kOptional, true).value_or("");
  s.overlays = overlays(f);
  s.advance = advance(f);
  return s;
}

MediaFile LessonParser::media(const Fields& f, const std::string& key, MediaKind kind) {
  MediaFile file;
  const auto src = f.string(key, Need::kRequired);
  if (!src) return file;
  file.src = *src;
  const ResolvedPath resolved = resolveLessonPath(dir_, *src);
  if (!resolved.error.empty()) {
    f.problem(key, resolved.error);
    return file;
  }
  file.path = resolved.path;
  auto [it, fresh] = probed_.try_emplace({resolved.path, kind});
  if (fresh) {
    try {
      it->second.info = probe_.probe(resolved.path, kind);
    } catch (const Error& e) {
      it->second.error = e.what();
    }
  }
  if (!it->second.error.empty()) f.problem(key, inQuotes(*src) + " " + it->second.error);
  file.size = it->second.info.size;
  file.duration_us = it->second.info.duration_us;
  return file;
}

void LessonParser::define(IdTable& table, const std::string& id, const std::string& path) {
  const auto [it, fresh] = table.where.emplace(id, path);
  if (!fresh) {
    problems_.add(
        path, table.kind + " id " + inQuotes(id) + " is used twice (first at " + it->second + ")");
    return;
  }
  table.order.push_back(id);
}

std::string LessonParser::reference(const Fields& f, const std::string& key, const IdTable& table,
                                    Need need) {
  if (need == Need::kRequired && f.missing(key)) return "";
  const Json* v = f.get(key);
  return v ? referenceAt(*v, f.pathOf(key), table) : "";
}

std::string LessonParser::referenceAt(const Json& v, const std::string& path,
                                      const IdTable& table) {
  if (!v.is_string()) {
    problems_.add(path, "must be " + table.kind + " id (a string), not " + lesson_json::typeOf(v));
    return "";
  }
  const std::string id = v.get<std::string>();
  if (table.where.count(id)) return id;
  const std::string defined = table.order.empty() ? "the lesson defines no " + table.kind + "s"
                                                  : lesson_json::expectedOneOf(id, table.order);
  problems_.add(path, table.kind + " " + inQuotes(id) + " is not defined; " + defined);
  return "";
}

void LessonParser::needInstruments(const Fields& f, const std::string& key,
                                   const std::string& what) {
  if (lesson_.instruments.empty())
    f.problem(key, what + " needs tracked instruments, and the lesson has no \"instruments\"");
}

std::optional<size_t> LessonParser::typeOf(const Json& j, const std::string& path,
                                           const std::vector<std::string>& types,
                                           const std::string& what) {
  if (!j.is_object()) {
    problems_.add(path, "must be " + what + " (an object), not " + lesson_json::typeOf(j));
    return std::nullopt;
  }
  // Only "type" is read here: the other keys are checked once the type says which are allowed.
  const Json type = Json::object({{"type", j.value("type", Json())}});
  const Fields f(problems_, type, path, {"type"}, what);
  if (!j.contains("type")) {
    f.objectProblem(what + " needs \"type\": one of " + lesson_json::listOf(types));
    return std::nullopt;
  }
  return f.choice("type", Need::kRequired, types);
}

}  // namespace lapar
