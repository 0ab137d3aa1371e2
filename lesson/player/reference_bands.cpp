#include "lesson/player/reference_bands.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "media/error.h"

namespace lapar {
namespace {

using Json = nlohmann::json;

[[noreturn]] void fail(const std::string& source, const std::string& path, const std::string& what) {
  throw Error(source + ": " + (path.empty() ? "/" : path) + ": " + what);
}

std::optional<double> bound(const Json& j, const std::string& source, const std::string& path) {
  if (j.is_null()) return std::nullopt;
  if (!j.is_number() || !std::isfinite(j.get<double>()))
    fail(source, path, "must be a number or null");
  return j.get<double>();
}

Range range(const Json& j, const std::string& source, const std::string& path) {
  if (!j.is_array() || j.size() != 2) fail(source, path, "must be [low, high] (null = open)");
  Range r{bound(j[0], source, path + "/0"), bound(j[1], source, path + "/1")};
  if (r.low && r.high && *r.low > *r.high) fail(source, path, "low is above high");
  return r;
}

bool knownKey(const std::string& key) {
  return metricFromKey(key).has_value() || key == "bimanual_dexterity";
}

std::map<std::string, Band> bands(const Json& j, const std::string& source,
                                  const std::string& path) {
  if (!j.is_object()) fail(source, path, "must be an object of metric bands");
  std::map<std::string, Band> out;
  for (const auto& [key, value] : j.items()) {
    const std::string p = path + "/" + key;
    if (!knownKey(key)) fail(source, p, "unknown metric (use the keys of lapar metrics' JSON)");
    if (!value.is_object() || !value.contains("good"))
      fail(source, p, "must be {\"good\": [low, high], \"acceptable\": [low, high]}");
    for (const auto& [field, unused] : value.items())
      if (field != "good" && field != "acceptable") fail(source, p + "/" + field, "unknown field");
    Band band{range(value["good"], source, p + "/good"), std::nullopt};
    if (value.contains("acceptable"))
      band.acceptable = range(value["acceptable"], source, p + "/acceptable");
    out[key] = band;
  }
  return out;
}

}  // namespace

BandStatus classify(const Band* band, std::optional<double> value) {
  if (!band || !value) return BandStatus::kNone;
  if (band->good.contains(*value)) return BandStatus::kGood;
  if (band->acceptable && band->acceptable->contains(*value)) return BandStatus::kAcceptable;
  return BandStatus::kOutside;
}

std::string toString(BandStatus status) {
  switch (status) {
    case BandStatus::kGood: return "good";
    case BandStatus::kAcceptable: return "acceptable";
    case BandStatus::kOutside: return "outside";
    default: return "none";
  }
}

const Band* ReferenceBands::find(const std::string& step, const std::string& key) const {
  if (!step.empty()) {
    const auto s = steps.find(step);
    if (s != steps.end()) {
      const auto b = s->second.find(key);
      if (b != s->second.end()) return &b->second;
    }
  }
  const auto b = metrics.find(key);
  return b == metrics.end() ? nullptr : &b->second;
}

ReferenceBands parseReferenceBands(const std::string& text, const std::string& source) {
  Json j;
  try {
    j = Json::parse(text);
  } catch (const Json::parse_error& e) {
    throw Error(source + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object()) fail(source, "", "must be an object");
  ReferenceBands out;
  out.source = source;
  for (const auto& [key, value] : j.items()) {
    if (key == "label") {
      if (!value.is_string()) fail(source, "/label", "must be a string");
      out.label = value.get<std::string>();
    } else if (key == "units") {
      if (value != "mm" && value != "px") fail(source, "/units", "must be \"mm\" or \"px\"");
      out.unit = value == "mm" ? LengthUnit::kMillimetre : LengthUnit::kPixel;
    } else if (key == "metrics") {
      out.metrics = bands(value, source, "/metrics");
    } else if (key == "steps") {
      if (!value.is_object()) fail(source, "/steps", "must be an object of steps");
      for (const auto& [step, b] : value.items())
        out.steps[step] = bands(b, source, "/steps/" + step);
    } else {
      fail(source, "/" + key, "unknown field (expected label, units, metrics, steps)");
    }
  }
  return out;
}

ReferenceBands readReferenceBands(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw Error(path.string() + ": cannot open the file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parseReferenceBands(buffer.str(), path.string());
}

}  // namespace lapar
