// Lesson -> lesson.json: one function per part of the format, defaults left out, then a printer
// that keeps short values on one line (as docs/LESSONS.md shows them).
#include "lesson/format/lesson_writer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "lesson/format/anchor_file.h"
#include "lesson/format/lesson_loader.h"
#include "lesson/format/lesson_names.h"

namespace lapar {
namespace {

using OrderedJson = nlohmann::ordered_json;  // keys stay in the order written
namespace names = lesson_names;
namespace fs = std::filesystem;

// Float noise (560.0000000001 from a radius recovered off an outline) is snapped away; real
// values keep every digit.
OrderedJson number(double v) {
  const double snapped = std::round(v * 1e6) / 1e6;
  if (std::abs(v - snapped) <= 1e-9 * std::max(1.0, std::abs(v))) v = snapped;
  if (v == std::trunc(v) && std::abs(v) < 1e15) return static_cast<int64_t>(v);
  return v;
}

OrderedJson point(const cv::Point2d& p) { return OrderedJson::array({number(p.x), number(p.y)}); }

OrderedJson points(const std::vector<cv::Point2d>& list) {
  OrderedJson out = OrderedJson::array();
  for (const cv::Point2d& p : list) out.push_back(point(p));
  return out;
}

OrderedJson rect(const cv::Rect2d& r) {
  return OrderedJson::array({number(r.x), number(r.y), number(r.width), number(r.height)});
}

std::string hex(const Color& c) {
  const auto byte = [](float v) {
    return static_cast<int>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
  };
  char text[10];
  if (byte(c.a) == 255)
    std::snprintf(text, sizeof(text), "#%02X%02X%02X", byte(c.r), byte(c.g), byte(c.b));
  else
    std::snprintf(text, sizeof(text), "#%02X%02X%02X%02X", byte(c.r), byte(c.g), byte(c.b),
                  byte(c.a));
  return text;
}

// Writes key = value unless value is the default.
void put(OrderedJson& j, const char* key, double v, double fallback) {
  if (v != fallback) j[key] = number(v);
}
void putColor(OrderedJson& j, const char* key, const Color& c, const Color& fallback) {
  if (hex(c) != hex(fallback)) j[key] = hex(c);
}

// A region in anchors.json's keys: "point" + "radius", "rect" or "polygon".
void region(OrderedJson& j, const AnchorRegion& r) {
  if (r.shape == RegionShape::kPoint) {
    j["point"] = point(r.point);
    j["radius"] = number(r.outline.empty() ? kDefaultAnchorRadiusPx : cv::norm(r.outline[0] - r.point));
  } else if (r.shape == RegionShape::kRect && r.outline.size() == 4) {
    const cv::Point2d tl = r.outline[0], br = r.outline[2];
    j["rect"] = rect({tl.x + 0.5, tl.y + 0.5, br.x - tl.x, br.y - tl.y});
  } else {
    j["polygon"] = points(r.outline);
  }
}

OrderedJson anchor(const AnchorSpec& a) {
  OrderedJson j;
  j["id"] = a.id;
  region(j, a.region);
  if (a.model != MotionModel::kHomography) j["model"] = toString(a.model);
  return j;
}

OrderedJson target(const LessonTarget& t) {
  OrderedJson j;
  j["id"] = t.id;
  if (!t.anchor.empty()) j["anchor"] = t.anchor;
  region(j, t.region);
  return j;
}

OrderedJson range(const std::array<double, 2>& r) { return OrderedJson::array({number(r[0]), number(r[1])}); }

OrderedJson detector(const DetectorSettings& d) {
  OrderedJson j;
  if (const auto* m = std::get_if<MarkerDetectorSettings>(&d)) {
    j["type"] = "marker";
    j["hue_deg"] = range(m->hue_deg);
    if (m->saturation) j["saturation"] = range(*m->saturation);
    if (m->min_value) j["min_value"] = number(*m->min_value);
    if (m->min_area_px) j["min_area_px"] = number(*m->min_area_px);
    if (m->tip_offset_widths) j["tip_offset_widths"] = number(*m->tip_offset_widths);
    if (m->width_mm) j["width_mm"] = number(*m->width_mm);
  } else if (const auto* s = std::get_if<ShaftDetectorSettings>(&d)) {
    j["type"] = "shaft";
    if (s->max_saturation) j["max_saturation"] = number(*s->max_saturation);
    if (s->min_length_px) j["min_length_px"] = number(*s->min_length_px);
  } else {
    j["type"] = "model";
    j["src"] = std::get<ModelDetectorSettings>(d).model.src;
  }
  return j;
}

OrderedJson instrument(const Instrument& i) {
  OrderedJson j;
  j["id"] = i.id;
  j["hand"] = toString(i.hand);
  if (i.detector) j["detector"] = detector(*i.detector);
  return j;
}

OrderedJson bandRange(const Range& r) {
  return OrderedJson::array({r.low ? number(*r.low) : OrderedJson(), r.high ? number(*r.high) : OrderedJson()});
}

OrderedJson bandMap(const std::map<std::string, Band>& bands) {
  OrderedJson j = OrderedJson::object();
  for (const auto& [key, band] : bands) {
    OrderedJson b;
    b["good"] = bandRange(band.good);
    if (band.acceptable) b["acceptable"] = bandRange(*band.acceptable);
    j[key] = b;
  }
  return j;
}

// A bands file's name (relative to the folder), or the bands inline when they came from
// lesson.json itself.
OrderedJson bands(const ReferenceBands& b, const fs::path& dir) {
  if (!b.source.empty() && b.source != kLessonFileName) {
    const fs::path source(b.source);
    return (source.is_absolute() ? source.lexically_relative(dir) : source).generic_string();
  }
  OrderedJson j;
  if (!b.label.empty()) j["label"] = b.label;
  if (b.unit) j["units"] = toString(*b.unit);
  if (!b.metrics.empty()) j["metrics"] = bandMap(b.metrics);
  if (!b.steps.empty()) {
    OrderedJson steps = OrderedJson::object();
    for (const auto& [step, map] : b.steps) steps[step] = bandMap(map);
    j["steps"] = steps;
  }
  return j;
}

void placement(OrderedJson& j, const Placement& p) {
  if (p.rect) {
    j["rect"] = rect(*p.rect);
    return;
  }
  j["corners"] = points({p.corners.begin(), p.corners.end()});
}

void outline(OrderedJson& j, const OutlineOverlay& o) {
  j["shape"] = toString(o.shape);
  if (o.shape == OutlineShape::kCircle) {
    j["center"] = point(o.center);
    j["radius_px"] = number(o.radius_px);
  } else if (o.shape == OutlineShape::kArrow) {
    j["from"] = point(o.points.size() > 0 ? o.points[0] : cv::Point2d());
    j["to"] = point(o.points.size() > 1 ? o.points[1] : cv::Point2d());
    put(j, "head_px", o.head_px, 16);
  } else {
    j["points"] = points(o.points);
  }
  putColor(j, "color", o.color, Color{});
  put(j, "width_px", o.width_px, 3);
  put(j, "dash_px", o.dash_px, 0);
  put(j, "gap_px", o.gap_px, o.dash_px);
  if (o.animation != Animation::kNone) j["animation"] = toString(o.animation);
  put(j, "period_s", o.period_s, 1);
}

void text(OrderedJson& j, const TextOverlay& t) {
  j["text"] = t.text;
  j["at"] = point(t.at);
  put(j, "size_px", t.size_px, 32);
  putColor(j, "color", t.color, Color{});
  putColor(j, "background", t.background, Color{0, 0, 0, 0});
  put(j, "padding_px", t.padding_px, 0);
  if (t.align != TextAlign::kLeft) j["align"] = names::kAligns[static_cast<size_t>(t.align)];
}

void hud(OrderedJson& j, const HudOverlay& h) {
  std::vector<HudWidget> all;
  for (size_t i = 0; i < names::kHudWidgets.size(); ++i) all.push_back(static_cast<HudWidget>(i));
  if (h.widgets != all) {
    j["widgets"] = OrderedJson::array();
    for (const HudWidget w : h.widgets) j["widgets"].push_back(toString(w));
  }
  if (!h.tools.empty()) j["tools"] = h.tools;
  if (h.at)
    j["at"] = point(*h.at);
  else if (h.corner != HudCorner::kTopLeft)
    j["corner"] = toString(h.corner);
  put(j, "scale", h.scale, 1);
  put(j, "out_of_view_after_s", h.out_of_view_after_s, 0.3);
}

void content(OrderedJson& j, const OverlayContent& c) {
  if (const auto* v = std::get_if<VideoOverlay>(&c)) {
    j["src"] = v->media.src;
    placement(j, v->placement);
    if (!v->loop) j["loop"] = false;
    put(j, "rate", v->rate, 1);
    put(j, "start_s", v->start_s, 0);
  } else if (const auto* i = std::get_if<ImageOverlay>(&c)) {
    j["src"] = i->media.src;
    placement(j, i->placement);
  } else if (const auto* o = std::get_if<OutlineOverlay>(&c)) {
    outline(j, *o);
  } else if (const auto* t = std::get_if<TextOverlay>(&c)) {
    text(j, *t);
  } else if (const auto* h = std::get_if<HudOverlay>(&c)) {
    hud(j, *h);
  } else if (const auto* tt = std::get_if<TipTrailOverlay>(&c)) {
    j["tool"] = tt->tool;
    put(j, "length_s", tt->length_s, 2);
    putColor(j, "color", tt->color, Color{1, 1, 0, 1});
    put(j, "width_px", tt->width_px, 3);
  } else if (const auto* g = std::get_if<TargetOverlay>(&c)) {
    const TargetOverlay fallback;
    j["target"] = g->target;
    putColor(j, "color", g->fill, fallback.fill);
    putColor(j, "border_color", g->border, fallback.border);
    put(j, "width_px", g->width_px, fallback.width_px);
    if (g->animation != Animation::kNone) j["animation"] = toString(g->animation);
    put(j, "period_s", g->period_s, 1);
  } else {
    const auto& m = std::get<Model3dOverlay>(c);
    j["src"] = m.media.src;
    if (m.tool.empty()) {
      j["at"] = point(m.at);
    } else {  // carried by a tracked tip
      j["tool"] = m.tool;
      put(j, "depth_mm", m.depth_mm, Model3dOverlay{}.depth_mm);
      if (m.shaft_from) j["shaft_from"] = point(*m.shaft_from);
      put(j, "elevation_deg", m.elevation_deg, Model3dOverlay{}.elevation_deg);
    }
    put(j, "scale", m.scale, 1);
    if (m.rotation_deg != cv::Vec3d(0, 0, 0))
      j["rotation_deg"] = OrderedJson::array(
          {number(m.rotation_deg[0]), number(m.rotation_deg[1]), number(m.rotation_deg[2])});
  }
}

OrderedJson overlay(const Overlay& o) {
  OrderedJson j;
  if (!o.id.empty() && o.id[0] != '/') j["id"] = o.id;  // "/steps/0/overlays/1": none given
  j["type"] = typeName(o.content);
  // Targets follow their target's anchor, trails none: the file names no anchor for them.
  const bool anchorable = !std::holds_alternative<TargetOverlay>(o.content) &&
                          !std::holds_alternative<TipTrailOverlay>(o.content);
  if (anchorable && !o.anchor.empty()) j["anchor"] = o.anchor;
  put(j, "show_from_s", o.show_from_s, 0);
  if (o.show_until_s) j["show_until_s"] = number(*o.show_until_s);
  put(j, "opacity", o.opacity, 1);
  content(j, o.content);
  return j;
}

OrderedJson trigger(const Trigger& t) {
  OrderedJson j;
  j["type"] = typeName(t);
  if (const auto* k = std::get_if<KeyTrigger>(&t)) {
    j["key"] = k->key;
  } else if (const auto* tt = std::get_if<TimeTrigger>(&t)) {
    j["after_s"] = number(tt->after_s);
  } else if (const auto* p = std::get_if<TipInTargetTrigger>(&t)) {
    j["target"] = p->target;
    if (!p->tool.empty()) j["tool"] = p->tool;
    put(j, "hold_s", p->hold_s, 0);
  } else if (const auto* m = std::get_if<MetricTrigger>(&t)) {
    j["metric"] = m->metric;
    if (!m->tool.empty() && m->tool != "dominant") j["tool"] = m->tool;
    if (m->scope != MetricScope::kStep) j["scope"] = toString(m->scope);
    if (m->at_least) j["at_least"] = number(*m->at_least);
    if (m->at_most) j["at_most"] = number(*m->at_most);
  } else {
    put(j, "hold_s", std::get<AllOutOfViewTrigger>(t).hold_s, 0);
  }
  return j;
}

OrderedJson advance(const std::vector<Trigger>& triggers) {
  if (triggers.size() == 1) return trigger(triggers[0]);
  OrderedJson j = OrderedJson::array();
  for (const Trigger& t : triggers) j.push_back(trigger(t));
  return j;
}

bool isDefaultAdvance(const std::vector<Trigger>& triggers) {
  if (triggers.size() != 1) return false;
  const auto* k = std::get_if<KeyTrigger>(&triggers[0]);
  return k && k->key == "space";
}

OrderedJson overlayList(const std::vector<Overlay>& list) {
  OrderedJson j = OrderedJson::array();
  for (const Overlay& o : list) j.push_back(overlay(o));
  return j;
}

OrderedJson step(const LessonStep& s) {
  OrderedJson j;
  j["id"] = s.id;
  j["title"] = s.title;
  if (!s.instructions.empty()) j["instructions"] = s.instructions;
  if (!s.overlays.empty()) j["overlays"] = overlayList(s.overlays);
  if (!isDefaultAdvance(s.advance)) j["advance"] = advance(s.advance);
  return j;
}

OrderedJson document(const Lesson& l) {
  OrderedJson j;
  j["lapar_lesson"] = kLessonFormatVersion;
  j["title"] = l.title;
  if (!l.description.empty()) j["description"] = l.description;
  if (l.level) j["level"] = toString(*l.level);
  j["reference_image"] = l.reference_image.src;
  const auto list = [&](const char* key, const auto& items, auto one) {
    if (items.empty()) return;
    j[key] = OrderedJson::array();
    for (const auto& item : items) j[key].push_back(one(item));
  };
  list("anchors", l.anchors, anchor);
  list("targets", l.targets, target);
  list("instruments", l.instruments, instrument);
  if (l.dominant_hand != Hand::kRight) j["dominant_hand"] = toString(l.dominant_hand);
  if (l.reference_bands) j["reference_bands"] = bands(*l.reference_bands, l.dir);
  if (!l.overlays.empty()) j["overlays"] = overlayList(l.overlays);
  list("steps", l.steps, step);
  return j;
}

// ---- printing ----

constexpr size_t kLineWidth = 100;

std::string oneLine(const OrderedJson& v) {
  if (v.is_object()) {
    std::string s = "{";
    for (auto it = v.begin(); it != v.end(); ++it)
      s += (it == v.begin() ? "" : ", ") + OrderedJson(it.key()).dump() + ": " + oneLine(it.value());
    return s + "}";
  }
  if (v.is_array()) {
    std::string s = "[";
    for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + oneLine(v[i]);
    return s + "]";
  }
  return v.dump();
}

void print(const OrderedJson& v, size_t indent, size_t used, std::string& out) {
  const std::string line = oneLine(v);
  const bool container = v.is_object() || v.is_array();
  if (!container || v.empty() || (indent > 0 && used + line.size() <= kLineWidth)) {
    out += line;
    return;
  }
  const std::string pad(indent + 2, ' ');
  out += v.is_object() ? "{\n" : "[\n";
  size_t i = 0;
  for (auto it = v.begin(); it != v.end(); ++it, ++i) {
    out += pad;
    size_t at = pad.size();
    if (v.is_object()) {
      const std::string key = OrderedJson(it.key()).dump() + ": ";
      out += key;
      at += key.size();
    }
    print(it.value(), indent + 2, at + 1, out);  // + 1: the comma
    out += i + 1 < v.size() ? ",\n" : "\n";
  }
  out += std::string(indent, ' ') + (v.is_object() ? "}" : "]");
}

}  // namespace

std::string writeLessonJson(const Lesson& lesson) {
  std::string out;
  print(document(lesson), 0, 0, out);
  return out + "\n";
}

}  // namespace lapar
