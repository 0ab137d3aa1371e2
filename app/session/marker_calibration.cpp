#include "app/session/marker_calibration.h"

#include <cstdio>

#include "media/error.h"

namespace lapar {
namespace {

// A band this much larger than the rectangle marked on it is more than the band: the colour
// also covers tissue or the background.
constexpr double kMaxBandToRegion = 20;

// The band that `params` finds for the colour's tool in the frame, which must be the one under
// `region`.
ToolCandidate findBand(const MarkerDetectorParams& params, const cv::Mat& frame,
                       const MarkerColour& colour, const cv::Rect& region, int64_t index) {
  ColourMarkerDetector detector(params);
  const std::string sampled = "the colour sampled from " + rectText(region) + " (hue " +
                              std::to_string(colour.hue_lo) + "-" + std::to_string(colour.hue_hi) +
                              ", saturation " + std::to_string(colour.sat_lo) + "-255)";
  for (const ToolCandidate& c : detector.detect(frame)) {
    if (c.label != colour.tool) continue;
    const cv::Point2d centre(region.x + region.width / 2.0, region.y + region.height / 2.0);
    if (!c.box_px.contains(centre))
      throw Error(sampled + " finds its largest patch in frame " + std::to_string(index) + " at " +
                  rectText(c.box_px) +
                  ", away from the band: it is not the band's "
                  "colour alone (tissue, another instrument's band?)");
    if (c.box_px.area() > kMaxBandToRegion * region.area())
      throw Error(sampled + " covers " + rectText(c.box_px) + " in frame " + std::to_string(index) +
                  ", far more than the band: it is not the band's colour "
                  "alone (mark more of the band, or the band is too like the tissue)");
    return c;
  }
  throw Error(sampled + " finds no band of at least " + std::to_string(int(params.min_area_px)) +
              " px in frame " + std::to_string(index) + ": mark a rectangle inside the band");
}

void replaceMarker(MarkerDetectorParams& params, const MarkerColour& colour) {
  for (MarkerColour& m : params.markers)
    if (m.tool == colour.tool) {
      m = colour;
      return;
    }
  params.markers.push_back(colour);
}

}  // namespace

std::string rectText(const cv::Rect& r) {
  return std::to_string(r.x) + "," + std::to_string(r.y) + "," + std::to_string(r.width) + "," +
         std::to_string(r.height);
}
std::string rectText(const cv::Rect2d& r) { return rectText(cv::Rect(r)); }

cv::Point2d MarkerCalibration::tipAt() const {
  return band.tip_px - cv::Point2d(band.shaft_dir[0], band.shaft_dir[1]) *
                           (colour.tip_offset_widths * band.width_px);
}

std::string MarkerCalibration::summary() const {
  char text[256];
  std::snprintf(text, sizeof text,
                "hue %d-%d, saturation %d-%d, value from %d; band %s px, %.1f px wide; tip %.2f "
                "band widths beyond it, at %.1f,%.1f",
                colour.hue_lo, colour.hue_hi, colour.sat_lo, colour.sat_hi, colour.val_lo,
                rectText(band.box_px).c_str(), band.width_px, colour.tip_offset_widths, tipAt().x,
                tipAt().y);
  return text;
}

MarkerCalibration calibrateMarker(const cv::Mat& frame, int64_t index, const cv::Rect& region,
                                  const std::optional<cv::Point2d>& tip, const std::string& tool,
                                  double width_mm, MarkerDetectorParams params) {
  const std::string size = std::to_string(frame.cols) + "x" + std::to_string(frame.rows);
  if ((region & cv::Rect(0, 0, frame.cols, frame.rows)) != region || region.area() <= 0)
    throw Error("the band rectangle " + rectText(region) + " is not inside the " + size + " frame");
  if (tip && !cv::Rect2d(0, 0, frame.cols, frame.rows).contains(*tip))
    throw Error("the tip " + std::to_string(tip->x) + "," + std::to_string(tip->y) +
                " is not inside the " + size + " frame");
  MarkerCalibration c;
  c.colour = sampleMarkerColour(frame, region, tool);
  for (const MarkerColour& old : params.markers)
    if (old.tool == tool) {
      c.colour.tip_offset_widths = old.tip_offset_widths;
      c.colour.width_mm = old.width_mm;
      c.had_entry = true;
    }
  if (width_mm > 0) c.colour.width_mm = width_mm;
  const double kept_offset = c.colour.tip_offset_widths;
  c.colour.tip_offset_widths = 0;
  replaceMarker(params, c.colour);
  c.band = findBand(params, frame, c.colour, region, index);
  c.colour.tip_offset_widths = tip ? tipOffsetWidths(c.band, *tip) : kept_offset;
  c.tip_set = tip.has_value();
  replaceMarker(params, c.colour);
  c.params = std::move(params);
  return c;
}

}  // namespace lapar
