#include "app/session/lesson_detectors.h"

#include <algorithm>
#include <cmath>

namespace lapar {

MarkerDetectorParams markerParamsOf(const Lesson& lesson) {
  MarkerDetectorParams p = defaultMarkerParams();
  std::vector<MarkerColour> colours;
  for (const Instrument& i : lesson.instruments) {
    const auto* m = i.detector ? std::get_if<MarkerDetectorSettings>(&*i.detector) : nullptr;
    if (!m) continue;
    MarkerColour c;
    c.tool = i.hand == Hand::kLeft ? "left" : "right";
    // Degrees 0..360 to OpenCV's hue 0..179; low > high still wraps through red.
    const auto hue = [](double deg) { return std::clamp(static_cast<int>(std::lround(deg / 2)), 0, 179); };
    c.hue_lo = hue(m->hue_deg[0]);
    c.hue_hi = hue(m->hue_deg[1]);
    if (m->saturation) {
      c.sat_lo = static_cast<int>(std::lround((*m->saturation)[0] * 255));
      c.sat_hi = static_cast<int>(std::lround((*m->saturation)[1] * 255));
    } else {
      c.sat_lo = p.markers.front().sat_lo;
    }
    if (m->min_value) c.val_lo = static_cast<int>(std::lround(*m->min_value * 255));
    if (m->min_area_px) p.min_area_px = *m->min_area_px;
    if (m->tip_offset_widths) c.tip_offset_widths = *m->tip_offset_widths;
    if (m->width_mm) c.width_mm = *m->width_mm;
    colours.push_back(c);
  }
  if (!colours.empty()) p.markers = colours;
  return p;
}

MarkerDetectorSettings lessonMarkerSettings(const MarkerColour& c) {
  MarkerDetectorSettings m;
  m.hue_deg = {2.0 * c.hue_lo, 2.0 * c.hue_hi};
  m.saturation = std::array<double, 2>{c.sat_lo / 255.0, c.sat_hi / 255.0};
  m.min_value = c.val_lo / 255.0;
  m.tip_offset_widths = c.tip_offset_widths;
  if (c.width_mm > 0) m.width_mm = c.width_mm;
  return m;
}

ShaftDetectorParams shaftParamsOf(const ShaftDetectorSettings& s, cv::Size reference) {
  ShaftDetectorParams p;
  if (s.max_saturation) p.sat_max = *s.max_saturation;
  const double diagonal = std::hypot(reference.width, reference.height);
  if (s.min_length_px && diagonal > 0) p.min_length_frac = *s.min_length_px / diagonal;
  return p;
}

const DetectorSettings* lessonDetectorSettings(const Lesson& lesson) {
  for (const Instrument& i : lesson.instruments)
    if (i.detector) return &*i.detector;
  return nullptr;
}

std::unique_ptr<ToolDetector> lessonToolDetector(const Lesson& lesson, cv::Size reference) {
  const DetectorSettings* settings = lessonDetectorSettings(lesson);
  if (!settings) return std::make_unique<ShaftDetector>();
  if (std::holds_alternative<MarkerDetectorSettings>(*settings))
    return std::make_unique<ColourMarkerDetector>(markerParamsOf(lesson));
  if (const auto* m = std::get_if<ModelDetectorSettings>(settings))
    return createToolDetector(m->model.path.string());
  return std::make_unique<ShaftDetector>(
      shaftParamsOf(std::get<ShaftDetectorSettings>(*settings), reference));
}

}  // namespace lapar
