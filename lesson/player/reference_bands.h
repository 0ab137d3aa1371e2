#pragma once
// Reference bands: the values a metric should fall in (e.g. experts' ranges), which colour the
// HUD and the report. Until lessons carry them, they come from a bands.json:
//
//   {"label": "Experts (thesis, table 14)", "units": "mm",
//    "metrics": {"path_length": {"good": [0, 3000], "acceptable": [0, 4500]},
//                "idle_time_pct": {"good": [null, 20], "acceptable": [null, 35]}},
//    "steps": {"suture": {"path_length": {"good": [0, 1500]}}}}
//
// A band is [low, high] (null = open); "acceptable" is optional and wider. "units" ("mm" or
// "px") must match the run's. Metric keys are those of the JSON output, plus
// "bimanual_dexterity". Per-step bands override the run-wide ones for that step.
// Errors throw lapar::Error naming the file and the JSON path. Does NOT decide colours for
// people (lesson/draw/hud.h and the report do).

#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "tracking/motion/motion_types.h"

namespace lapar {

struct Range {
  std::optional<double> low, high;
  bool contains(double v) const { return (!low || v >= *low) && (!high || v <= *high); }
};

struct Band {
  Range good;
  std::optional<Range> acceptable;
};

enum class BandStatus { kNone, kGood, kAcceptable, kOutside };
BandStatus classify(const Band* band, std::optional<double> value);
std::string toString(BandStatus status);  // "none", "good", "acceptable", "outside"

struct ReferenceBands {
  std::string source, label;
  std::optional<LengthUnit> unit;
  std::map<std::string, Band> metrics;
  std::map<std::string, std::map<std::string, Band>> steps;
  // The band for a metric key in a step ("" = the whole task); nullptr when there is none.
  const Band* find(const std::string& step, const std::string& key) const;
};

ReferenceBands parseReferenceBands(const std::string& text, const std::string& source);
ReferenceBands readReferenceBands(const std::filesystem::path& path);

}  // namespace lapar
