// LessonParser's overlays: the keys common to all, a placement, and each type's own fields.
#include <algorithm>
#include <cstdio>
#include <map>

#include "lesson/format/lesson_names.h"
#include "lesson/format/lesson_parser.h"
#include "media/message_text.h"

namespace lapar {
namespace {

using lesson_json::Bound;
using lesson_json::Json;
using lesson_json::Need;
namespace names = lesson_names;
using lesson_json::inQuotes;

std::string withArticle(const std::string& word) {
  const bool vowel = !word.empty() && std::string("aeiou").find(word[0]) != std::string::npos;
  return (vowel ? "an " : "a ") + word;
}

const std::vector<std::string> kCommonKeys = {"id",          "type",         "anchor",
                                              "show_from_s", "show_until_s", "opacity"};
// Each type's own keys, in the order of names::kOverlayTypes.
const std::vector<std::vector<std::string>> kTypeKeys = {
    {"src", "rect", "corners", "loop", "rate", "start_s"},
    {"src", "rect", "corners"},
    {"shape", "points", "center", "radius_px", "from", "to", "head_px", "color", "width_px",
     "dash_px", "gap_px", "animation", "period_s"},
    {"text", "at", "size_px", "color", "background", "padding_px", "align"},
    {"widgets", "tools", "corner", "at", "scale", "out_of_view_after_s"},
    {"tool", "length_s", "color", "width_px"},
    {"target", "color", "border_color", "width_px", "animation", "period_s"},
    {"src", "at", "scale", "rotation_deg", "tool", "depth_mm", "shaft_from", "elevation_deg"},
};

// The outline shapes that use each geometry key.
const std::map<std::string, std::vector<std::string>> kShapeKeys = {
    {"points", {"polyline", "polygon"}},
    {"center", {"circle"}},
    {"radius_px", {"circle"}},
    {"from", {"arrow"}},
    {"to", {"arrow"}},
    {"head_px", {"arrow"}}};

// Corners in order tl, tr, br, bl make a convex quadrilateral turning clockwise on the screen
// (y down), so the picture is neither folded nor mirrored.
bool convexClockwise(const std::vector<cv::Point2d>& c) {
  for (size_t i = 0; i < 4; ++i) {
    const cv::Point2d e1 = c[(i + 1) % 4] - c[i], e2 = c[(i + 2) % 4] - c[(i + 1) % 4];
    if (!(e1.x * e2.y - e1.y * e2.x > 0)) return false;
  }
  return true;
}

std::array<cv::Point2d, 4> rectEdges(const cv::Rect2d& r) {
  const double x0 = r.x - 0.5, y0 = r.y - 0.5, x1 = x0 + r.width, y1 = y0 + r.height;
  return {cv::Point2d(x0, y0), {x1, y0}, {x1, y1}, {x0, y1}};
}

bool hasExtension(const std::string& src, const std::vector<std::string>& extensions) {
  const std::string ext = lowercase(std::filesystem::path(src).extension().string());
  return std::find(extensions.begin(), extensions.end(), ext) != extensions.end();
}

}  // namespace

std::vector<Overlay> LessonParser::overlays(const Fields& f) {
  std::vector<Overlay> out;
  const Json* list = f.array("overlays", Need::kOptional);
  if (!list) return out;
  for (size_t i = 0; i < list->size(); ++i)
    out.push_back(overlay((*list)[i], f.pathOf("overlays") + "/" + std::to_string(i)));
  return out;
}

Overlay LessonParser::overlay(const Json& j, const std::string& path) {
  Overlay o;
  o.id = o.json_path = path;
  const auto type = typeOf(j, path, names::kOverlayTypes, "an overlay");
  if (!type) return o;
  std::vector<std::string> keys = kCommonKeys;
  keys.insert(keys.end(), kTypeKeys[*type].begin(), kTypeKeys[*type].end());
  const Fields f(problems_, j, path, keys, withArticle(names::kOverlayTypes[*type]) + " overlay");
  if (const auto id = f.id("id", Need::kOptional)) {
    o.id = *id;
    define(overlay_ids_, o.id, f.pathOf("id"));
  }
  o.anchor = reference(f, "anchor", anchor_ids_, Need::kOptional);
  o.show_from_s = f.number("show_from_s", 0.0, Bound::kNonNegative);
  o.show_until_s = f.number("show_until_s", Need::kOptional, Bound::kPositive);
  if (o.show_until_s && *o.show_until_s <= o.show_from_s)
    f.problem("show_until_s",
              "must be after show_from_s (" + lesson_json::numberText(o.show_from_s) + " s)");
  o.opacity = f.number("opacity", 1.0, Bound::kFraction);
  o.content = overlayContent(*type, f, o);
  return o;
}

OverlayContent LessonParser::overlayContent(size_t type, const Fields& f, Overlay& o) {
  if ((type == 5 || type == 6) && f.has("anchor"))
    f.problem("anchor", type == 5 ? "a tip trail is drawn where the tip was, on no anchor"
                                  : "a target overlay follows its target's anchor; set "
                                    "\"anchor\" on the target");
  switch (type) {
    case 0:
      return videoOverlay(f);
    case 1:
      return imageOverlay(f);
    case 2:
      return outlineOverlay(f);
    case 3:
      return textOverlay(f);
    case 4:
      return hudOverlay(f, o);
    case 5:
      return tipTrailOverlay(f);
    case 6:
      return targetOverlay(f, o);
    default:
      return model3dOverlay(f);
  }
}

Placement LessonParser::placement(const Fields& f) {
  Placement p;
  const bool rect = f.has("rect"), corners = f.has("corners");
  if (rect && corners) {
    f.objectProblem("has both \"rect\" and \"corners\"; give one placement");
    return p;
  }
  if (!rect && !corners) {
    f.objectProblem(
        "needs a placement: \"rect\": [x, y, width, height] or \"corners\": "
        "[top-left, top-right, bottom-right, bottom-left]");
    return p;
  }
  if (rect) {
    p.rect = f.rect("rect", Need::kRequired);
    if (p.rect) p.corners = rectEdges(*p.rect);
    return p;
  }
  const auto c = f.points("corners", Need::kRequired, 0);
  if (!c) return p;
  if (c->size() != 4 || !convexClockwise(*c)) {
    f.problem("corners",
              "must be 4 points [top-left, top-right, bottom-right, bottom-left] "
              "making a convex quadrilateral, clockwise on the screen");
    return p;
  }
  std::copy(c->begin(), c->end(), p.corners.begin());
  return p;
}

VideoOverlay LessonParser::videoOverlay(const Fields& f) {
  VideoOverlay v;
  v.media = media(f, "src", MediaKind::kVideo);
  v.placement = placement(f);
  v.loop = f.boolean("loop", v.loop);
  v.rate = f.number("rate", v.rate, Bound::kPositive);
  v.start_s = f.number("start_s", v.start_s, Bound::kNonNegative);
  if (v.media.duration_us > 0 && v.start_s * 1e6 >= static_cast<double>(v.media.duration_us)) {
    char length[32];
    std::snprintf(length, sizeof(length), "%.2f", v.media.duration_us / 1e6);
    f.problem("start_s",
              "is past the end of " + inQuotes(v.media.src) + " (" + length + " s long)");
  }
  return v;
}

ImageOverlay LessonParser::imageOverlay(const Fields& f) {
  return {media(f, "src", MediaKind::kImage), placement(f)};
}

OutlineOverlay LessonParser::outlineOverlay(const Fields& f) {
  OutlineOverlay o;
  const auto shape = f.choice("shape", Need::kRequired, names::kShapes);
  if (shape) {
    o.shape = static_cast<OutlineShape>(*shape);
    for (const auto& [key, shapes] : kShapeKeys)
      if (f.has(key) &&
          std::find(shapes.begin(), shapes.end(), names::kShapes[*shape]) == shapes.end())
        f.problem(key, "goes with " + lesson_json::listOf(shapes) + " outlines, not " +
                           names::kShapes[*shape]);
  }
  if (o.shape == OutlineShape::kPolyline || o.shape == OutlineShape::kPolygon) {
    const size_t min = o.shape == OutlineShape::kPolygon ? 3 : 2;
    if (shape) o.points = f.points("points", Need::kRequired, min).value_or(o.points);
  } else if (o.shape == OutlineShape::kCircle) {
    o.center = f.point("center", Need::kRequired).value_or(o.center);
    o.radius_px = f.number("radius_px", Need::kRequired, Bound::kPositive).value_or(1.0);
  } else {
    const auto from = f.point("from", Need::kRequired), to = f.point("to", Need::kRequired);
    if (from && to) o.points = {*from, *to};
    if (from && to && *from == *to) f.problem("to", "must differ from \"from\"");
    o.head_px = f.number("head_px", o.head_px, Bound::kPositive);
  }
  o.color = f.color("color", o.color);
  o.width_px = f.number("width_px", o.width_px, Bound::kPositive);
  o.dash_px = f.number("dash_px", o.dash_px, Bound::kNonNegative);
  o.gap_px = f.number("gap_px", o.dash_px, Bound::kNonNegative);
  o.animation = static_cast<Animation>(
      f.choice("animation", Need::kOptional, names::kAnimations).value_or(0));
  if (o.animation == Animation::kMarchingDashes && !(o.dash_px > 0 && o.gap_px > 0))
    f.problem("animation",
              "\"marching_dashes\" needs a dashed line (\"dash_px\" and \"gap_px\""
              " > 0)");
  o.period_s = f.number("period_s", o.period_s, Bound::kPositive);
  return o;
}

TextOverlay LessonParser::textOverlay(const Fields& f) {
  TextOverlay t;
  t.text = f.string("text", Need::kRequired).value_or("");
  t.at = f.point("at", Need::kRequired).value_or(t.at);
  t.size_px = f.number("size_px", t.size_px, Bound::kPositive);
  t.color = f.color("color", t.color);
  t.background = f.color("background", t.background);
  t.padding_px = f.number("padding_px", t.padding_px, Bound::kNonNegative);
  t.align = static_cast<TextAlign>(f.choice("align", Need::kOptional, names::kAligns).value_or(0));
  return t;
}

HudOverlay LessonParser::hudOverlay(const Fields& f, const Overlay& o) {
  HudOverlay h;
  if (const Json* widgets = f.array("widgets", Need::kOptional)) {
    if (widgets->empty()) f.problem("widgets", "needs at least one widget (or leave it out: all)");
    for (size_t i = 0; i < widgets->size(); ++i) {
      const Json& w = (*widgets)[i];
      const std::string path = f.pathOf("widgets") + "/" + std::to_string(i);
      const auto it = w.is_string() ? std::find(names::kHudWidgets.begin(),
                                                names::kHudWidgets.end(), w.get<std::string>())
                                    : names::kHudWidgets.end();
      if (it == names::kHudWidgets.end()) {
        problems_.add(path, "unknown HUD widget " + lesson_json::shown(w) + "; " +
                                lesson_json::expectedOneOf(
                                    w.is_string() ? w.get<std::string>() : "", names::kHudWidgets));
        continue;
      }
      const auto widget = static_cast<HudWidget>(it - names::kHudWidgets.begin());
      if (std::find(h.widgets.begin(), h.widgets.end(), widget) != h.widgets.end())
        problems_.add(path, "widget " + inQuotes(*it) + " is listed twice");
      else
        h.widgets.push_back(widget);
    }
  } else {
    for (size_t i = 0; i < names::kHudWidgets.size(); ++i)
      h.widgets.push_back(static_cast<HudWidget>(i));
  }
  if (const Json* tools = f.array("tools", Need::kOptional)) {
    for (size_t i = 0; i < tools->size(); ++i) {
      const Json& t = (*tools)[i];
      const std::string path = f.pathOf("tools") + "/" + std::to_string(i);
      const std::string id = referenceAt(t, path, instrument_ids_);
      if (id.empty()) continue;
      if (std::find(h.tools.begin(), h.tools.end(), id) != h.tools.end())
        problems_.add(path, "instrument " + inQuotes(id) + " is listed twice");
      else
        h.tools.push_back(id);
    }
  }
  if (f.has("corner") && f.has("at")) f.problem("at", "give \"corner\" or \"at\", not both");
  h.corner =
      static_cast<HudCorner>(f.choice("corner", Need::kOptional, names::kCorners).value_or(0));
  h.at = f.point("at", Need::kOptional);
  if (!h.at && !o.anchor.empty())
    if (const AnchorSpec* a = lesson_.findAnchor(o.anchor)) h.at = a->region.point;
  h.scale = f.number("scale", h.scale, Bound::kPositive);
  h.out_of_view_after_s =
      f.number("out_of_view_after_s", h.out_of_view_after_s, Bound::kNonNegative);
  return h;
}

TipTrailOverlay LessonParser::tipTrailOverlay(const Fields& f) {
  TipTrailOverlay t;
  t.color = Color{1, 1, 0, 1};
  t.tool = reference(f, "tool", instrument_ids_, Need::kRequired);
  t.length_s = f.number("length_s", t.length_s, Bound::kPositive);
  t.color = f.color("color", t.color);
  t.width_px = f.number("width_px", t.width_px, Bound::kPositive);
  return t;
}

TargetOverlay LessonParser::targetOverlay(const Fields& f, Overlay& o) {
  TargetOverlay t;
  t.target = reference(f, "target", target_ids_, Need::kRequired);
  if (const LessonTarget* target = lesson_.findTarget(t.target)) o.anchor = target->anchor;
  t.fill = f.color("color", t.fill);
  t.border = f.color("border_color", t.border);
  t.width_px = f.number("width_px", t.width_px, Bound::kNonNegative);
  t.animation = static_cast<Animation>(
      f.choice("animation", Need::kOptional, names::kAnimations).value_or(0));
  if (t.animation == Animation::kMarchingDashes) {
    f.problem("animation", "a target overlay animates with \"none\" or \"pulse\"");
    t.animation = Animation::kNone;
  }
  t.period_s = f.number("period_s", t.period_s, Bound::kPositive);
  return t;
}

Model3dOverlay LessonParser::model3dOverlay(const Fields& f) {
  Model3dOverlay m;
  const auto src = f.string("src", Need::kRequired);
  if (src && !hasExtension(*src, {".gltf", ".glb"}))
    f.problem("src", inQuotes(*src) + " is not a glTF model: expected a .gltf or .glb file");
  else if (src)
    m.media = media(f, "src", MediaKind::kModel3d);
  if (f.has("tool")) {
    // Carried by a tracked tip: no anchor, no place on a plane.
    m.tool = reference(f, "tool", instrument_ids_, Need::kRequired);
    if (f.has("anchor"))
      f.problem("anchor", "a model on a tool follows its tip, on no anchor: give \"tool\" or "
                          "\"anchor\", not both");
    if (f.has("at"))
      f.problem("at", "a model on a tool is drawn at its tip; \"at\" places a model on an "
                      "anchor's plane");
    m.depth_mm = f.number("depth_mm", m.depth_mm, Bound::kPositive);
    m.shaft_from = f.point("shaft_from", Need::kOptional);
    m.elevation_deg = f.number("elevation_deg", m.elevation_deg, Bound::kNonNegative);
    if (m.elevation_deg > 90) {
      f.problem("elevation_deg", "must be 0..90 (degrees out of the picture towards the camera), not " +
                                     lesson_json::numberText(m.elevation_deg));
      m.elevation_deg = 45;
    }
  } else {
    m.at = f.point("at", Need::kRequired).value_or(m.at);
    for (const char* key : {"depth_mm", "shaft_from", "elevation_deg"})
      if (f.has(key)) f.problem(key, "is for a model on a tool (\"tool\"), not on an anchor's plane");
  }
  m.scale = f.number("scale", m.scale, Bound::kPositive);
  if (const Json* r = f.get("rotation_deg")) {
    if (!r->is_array() || r->size() != 3) {
      f.problem("rotation_deg", "must be [x, y, z] (three numbers of degrees)");
    } else {
      for (int i = 0; i < 3; ++i)
        m.rotation_deg[i] =
            lesson_json::numberAt(problems_, (*r)[i],
                                  f.pathOf("rotation_deg") + "/" + std::to_string(i), Bound::kAny)
                .value_or(0.0);
    }
  }
  return m;
}

}  // namespace lapar
