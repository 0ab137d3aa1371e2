#include "lesson/format/anchor_file.h"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "media/error.h"
#include "media/message_text.h"

namespace lapar {
namespace {

using Json = nlohmann::json;

// One problem found deep in a value; caught where the problem is reported, so each part of an
// anchor (keys, id, region, model) is checked even when another part is wrong.
struct Problem {
  std::string path, what;
};

class Context {
 public:
  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw Problem{path, what};
  }
};

// Runs `check`, handing a problem it raises to `report`. Returns whether it went through.
template <typename F>
bool reported(const JsonProblemSink& report, F&& check) {
  try {
    check();
    return true;
  } catch (const Problem& p) {
    report(p.path, p.what);
    return false;
  }
}

// The sink of anchors.json: the first problem throws, with the file's name.
JsonProblemSink throwingSink(const std::string& source) {
  return [source](const std::string& path, const std::string& what) {
    throw Error(source + ": " + (path.empty() ? "/" : path) + ": " + what);
  };
}

double number(const Json& j, const std::string& path, const Context& c) {
  if (!j.is_number()) c.fail(path, "must be a number, not " + std::string(j.type_name()));
  const double v = j.get<double>();
  if (!std::isfinite(v)) c.fail(path, "must be a finite number");
  return v;
}

cv::Point2d point(const Json& j, const std::string& path, const Context& c) {
  if (!j.is_array() || j.size() != 2) c.fail(path, "must be [x, y] (two numbers)");
  return {number(j[0], path + "/0", c), number(j[1], path + "/1", c)};
}

AnchorRegion region(const Json& a, const std::string& path, const Context& c) {
  const int kinds = a.contains("point") + a.contains("rect") + a.contains("polygon");
  if (kinds == 0) c.fail(path, "needs a region: one of \"point\", \"rect\" or \"polygon\"");
  if (kinds > 1) c.fail(path, "has more than one of \"point\", \"rect\" and \"polygon\"");
  if (a.contains("radius") && !a.contains("point"))
    c.fail(path + "/radius", "goes with \"point\" only");
  if (a.contains("point")) {
    const cv::Point2d p = point(a["point"], path + "/point", c);
    double radius = kDefaultAnchorRadiusPx;
    if (a.contains("radius")) {
      radius = number(a["radius"], path + "/radius", c);
      if (!(radius > 0)) c.fail(path + "/radius", "must be a positive number of pixels");
    }
    return pointRegion(p, radius);
  }
  if (a.contains("rect")) {
    const Json& r = a["rect"];
    const std::string rp = path + "/rect";
    if (!r.is_array() || r.size() != 4) c.fail(rp, "must be [x, y, width, height]");
    const cv::Rect2d rect(number(r[0], rp + "/0", c), number(r[1], rp + "/1", c),
                          number(r[2], rp + "/2", c), number(r[3], rp + "/3", c));
    if (!(rect.width > 0 && rect.height > 0)) c.fail(rp, "needs a positive width and height");
    return rectRegion(rect);
  }
  const Json& poly = a["polygon"];
  const std::string pp = path + "/polygon";
  if (!poly.is_array()) c.fail(pp, "must be a list of [x, y] points");
  if (poly.size() < 3) c.fail(pp, "needs at least 3 points");
  std::vector<cv::Point2d> points;
  for (size_t i = 0; i < poly.size(); ++i)
    points.push_back(point(poly[i], pp + "/" + std::to_string(i), c));
  try {
    return polygonRegion(points);
  } catch (const UsageError&) {
    c.fail(pp, "has no area (its points are collinear or repeated)");
  }
}

void checkKeys(const Json& a, const std::string& path, const JsonProblemSink& report) {
  static const std::set<std::string> kKeys = {"id", "point", "radius", "rect", "polygon",
                                              "model"};
  for (const auto& item : a.items())
    if (!kKeys.count(item.key()))
      report(path + "/" + item.key(),
             "unknown key; expected id, point, radius, rect, polygon or model");
}

std::string anchorId(const Json& a, const std::string& path, const Context& c) {
  if (!a.contains("id")) c.fail(path, "needs an \"id\"");
  if (!a["id"].is_string() || a["id"].get<std::string>().empty())
    c.fail(path + "/id", "must be a non-empty string");
  return a["id"].get<std::string>();
}

MotionModel motionModel(const Json& a, const std::string& path, const Context& c) {
  if (!a.contains("model")) return MotionModel::kHomography;
  if (!a["model"].is_string()) c.fail(path + "/model", "must be a string");
  try {
    return parseMotionModel(a["model"].get<std::string>());
  } catch (const UsageError&) {
    c.fail(path + "/model", "unknown model \"" + a["model"].get<std::string>() +
                                "\": expected homography, similarity or translation");
  }
}

}  // namespace

AnchorFile parseAnchorJson(const std::string& text, const std::string& source) {
  const JsonProblemSink fail = throwingSink(source);
  Json root;
  try {
    root = Json::parse(text);
  } catch (const Json::parse_error& e) {
    throw Error(source + ": not valid JSON: " + e.what());
  }
  if (!root.is_object()) fail("", "must be an object with \"anchors\"");
  for (const auto& item : root.items())
    if (item.key() != "reference_frame" && item.key() != "anchors")
      fail("/" + item.key(), "unknown key; expected reference_frame or anchors");
  AnchorFile file;
  file.source = source;
  if (root.contains("reference_frame")) {
    const Json& r = root["reference_frame"];
    if (!r.is_number_integer() || r.get<int64_t>() < 0)
      fail("/reference_frame", "must be a frame index (an integer >= 0)");
    file.reference_frame = r.get<int64_t>();
  }
  if (!root.contains("anchors")) fail("", "needs \"anchors\"");
  const Json& anchors = root["anchors"];
  if (!anchors.is_array()) fail("/anchors", "must be a list of anchors");
  if (anchors.empty()) fail("/anchors", "needs at least one anchor");
  std::set<std::string> ids;
  for (size_t i = 0; i < anchors.size(); ++i) {
    const std::string path = "/anchors/" + std::to_string(i);
    AnchorSpec spec = *parseAnchorSpec(anchors[i], path, fail);
    if (!ids.insert(spec.id).second) fail(path + "/id", "\"" + spec.id + "\" is used twice");
    file.anchors.push_back(std::move(spec));
  }
  return file;
}

std::optional<AnchorRegion> parseAnchorRegion(const Json& j, const std::string& path,
                                              const JsonProblemSink& report) {
  std::optional<AnchorRegion> out;
  reported(report, [&] { out = region(j, path, Context()); });
  return out;
}

std::optional<AnchorSpec> parseAnchorSpec(const Json& a, const std::string& path,
                                          const JsonProblemSink& report) {
  if (!a.is_object()) {
    report(path, "must be an object with \"id\" and a region");
    return std::nullopt;
  }
  const Context c;
  AnchorSpec spec;
  checkKeys(a, path, report);
  bool ok = reported(report, [&] { spec.id = anchorId(a, path, c); });
  ok = reported(report, [&] { spec.region = region(a, path, c); }) && ok;
  ok = reported(report, [&] { spec.model = motionModel(a, path, c); }) && ok;
  if (!ok) return std::nullopt;
  return spec;
}

AnchorFile readAnchorFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot read the anchors file");
  std::stringstream text;
  text << in.rdbuf();
  return parseAnchorJson(text.str(), path);
}

std::string anchorFrameProblem(const AnchorSpec& a, cv::Size size) {
  const cv::Rect2d frame(-0.5, -0.5, size.width, size.height);
  const std::string frame_text = sizeText(size);
  if (!frame.contains(a.region.point))
    return "anchor '" + a.id + "' lies outside the " + frame_text + " reference frame";
  if (fractionInside(a.region.outline, size) < 0.5)
    return "less than half of anchor '" + a.id + "' lies inside the " + frame_text +
           " reference frame";
  return "";
}

void checkAnchorsInFrame(const AnchorFile& file, cv::Size size) {
  for (size_t i = 0; i < file.anchors.size(); ++i) {
    const std::string problem = anchorFrameProblem(file.anchors[i], size);
    if (!problem.empty())
      throw Error(file.source + ": /anchors/" + std::to_string(i) + ": " + problem);
  }
}

}  // namespace lapar
