#pragma once
// LessonParser: lesson.json's parsed document -> Lesson, reporting every problem it finds.
// Definitions (anchors, targets, instruments) are read before the overlays and steps that use
// them, whatever the order of the keys in the file, so references are checked as they are met;
// media are resolved inside the folder and probed once each.
//
// Internal to lesson/: use loadLesson / parseLesson (lesson_loader.h). The work is split over
// lesson_parser.cpp (the document, definitions, steps), lesson_parse_overlays.cpp and
// lesson_parse_triggers.cpp.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "lesson/format/lesson.h"
#include "lesson/format/lesson_json.h"
#include "lesson/format/lesson_loader.h"

namespace lapar {

class LessonParser {
 public:
  using Json = lesson_json::Json;
  using Fields = lesson_json::Fields;

  // `dir` must be canonical.
  LessonParser(const std::filesystem::path& dir, const MediaProbe& probe,
               std::vector<LessonProblem>& problems);
  Lesson parse(const Json& root);

 private:
  struct Probed {
    MediaInfo info;
    std::string error;
  };
  // Where each id of one kind was first defined, for duplicate and reference checks.
  struct IdTable {
    std::string kind;                          // "anchor", "target", ...
    std::map<std::string, std::string> where;  // id -> JSON Pointer
    std::vector<std::string> order;            // ids in definition order
  };

  bool version(const Json& root);
  void header(const Fields& f);
  void anchors(const Fields& f);
  void targets(const Fields& f);
  LessonTarget target(const Json& j, const std::string& path);
  void instruments(const Fields& f);
  Instrument instrument(const Json& j, const std::string& path);
  std::optional<DetectorSettings> detector(const Fields& parent);
  void dominantHand(const Fields& f);
  void referenceBands(const Fields& f);
  void checkBandSteps();
  void steps(const Fields& f);
  LessonStep step(const Json& j, const std::string& path);

  // lesson_parse_overlays.cpp
  std::vector<Overlay> overlays(const Fields& f);
  Overlay overlay(const Json& j, const std::string& path);
  OverlayContent overlayContent(size_t type, const Fields& f, Overlay& overlay);
  Placement placement(const Fields& f);
  VideoOverlay videoOverlay(const Fields& f);
  ImageOverlay imageOverlay(const Fields& f);
  OutlineOverlay outlineOverlay(const Fields& f);
  TextOverlay textOverlay(const Fields& f);
  HudOverlay hudOverlay(const Fields& f, const Overlay& overlay);
  TipTrailOverlay tipTrailOverlay(const Fields& f);
  TargetOverlay targetOverlay(const Fields& f, Overlay& overlay);
  Model3dOverlay model3dOverlay(const Fields& f);

  // lesson_parse_triggers.cpp
  std::vector<Trigger> advance(const Fields& step);
  Trigger trigger(const Json& j, const std::string& path);
  MetricTrigger metricTrigger(const Fields& f);

  // Shared checks.
  // A file of the folder at f[key], resolved and probed as `kind`.
  MediaFile media(const Fields& f, const std::string& key, MediaKind kind);
  // Records `id` as defined at `path`; reports it when it is already.
  void define(IdTable& table, const std::string& id, const std::string& path);
  // f[key] names an id of `table` (reported otherwise); "" when absent or unknown.
  std::string reference(const Fields& f, const std::string& key, const IdTable& table,
                        lesson_json::Need need);
  std::string referenceAt(const Json& v, const std::string& path, const IdTable& table);
  // Reports f[key] when the lesson has no instrument (for what needs tracked tips).
  void needInstruments(const Fields& f, const std::string& key, const std::string& what);
  // The object at `path` with a "type" out of `types`; nullopt (reported) when it has none.
  std::optional<size_t> typeOf(const Json& j, const std::string& path,
                               const std::vector<std::string>& types, const std::string& what);

  std::filesystem::path dir_;
  const MediaProbe& probe_;
  lesson_json::Problems problems_;
  std::map<std::pair<std::filesystem::path, MediaKind>, Probed> probed_;
  IdTable anchor_ids_{"anchor", {}, {}}, target_ids_{"target", {}, {}};
  IdTable instrument_ids_{"instrument", {}, {}}, step_ids_{"step", {}, {}};
  IdTable overlay_ids_{"overlay", {}, {}};
  Lesson lesson_;
};

}  // namespace lapar
