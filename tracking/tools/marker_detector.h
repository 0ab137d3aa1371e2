#pragma once
// ColourMarkerDetector: the thesis's colour-marker detector (ch. IV). Each instrument wears a
// coloured band on the distal shaft; pixels whose hue and saturation fall in that instrument's
// H-S range (value above a floor: dark pixels have no reliable hue) are segmented, cleaned by a
// morphological opening and grouped into connected components. The band's long axis is the
// shaft; its distal end is the end the shaft does not continue from, and the tip lies beyond
// it by a configurable offset (in band widths, so it scales with depth).
//
// The calibration step, sampleMarkerColour, samples an H-S range from a region the user clicked
// on a frame. Marker files (FileStorage YAML, `detector: marker`) hold the ranges.
//
// Expected usage:
//   MarkerDetectorParams p = readMarkerFile("markers.yml");     // or defaultMarkerParams()
//   ColourMarkerDetector detector(p);
//   auto candidates = detector.detect(bgr);                   // labelled "left" / "right"
//
// It does NOT track or smooth, and assumes the band is longer along the shaft than across it.

#include <filesystem>
#include <string>
#include <vector>

#include "tracking/tools/tool_detector.h"

namespace lapar {

struct MarkerColour {
  std::string tool = "left";   // the instrument that wears it
  int hue_lo = 0, hue_hi = 179;  // OpenCV hue 0..179; hue_lo > hue_hi wraps through red
  int sat_lo = 80, sat_hi = 255;
  int val_lo = 40;
  double tip_offset_widths = 0;  // band's distal end to the tip, in apparent band widths
  double width_mm = 0;           // band width across the shaft (monocular depth); 0 = unknown
};

struct MarkerDetectorParams {
  std::vector<MarkerColour> markers;
  int opening_px = 3;         // opening kernel at the working scale (removes speckle)
  double min_area_px = 12;    // smallest band, at the working scale
  int work_width_px = 640;    // wider frames are segmented at this width, then refined
  int max_per_marker = 1;     // candidates per colour (one instrument wears each colour)
};

// Green band on the left instrument, blue on the right (colours that tissue does not have).
MarkerDetectorParams defaultMarkerParams();

// Samples the H-S range of the coloured pixels in `region` of a BGR frame (the calibration
// step: the user clicks the band). Robust percentiles with a margin; hue ranges that cross red
// wrap. Throws lapar::Error when the region holds too few coloured pixels.
MarkerColour sampleMarkerColour(const cv::Mat& bgr, const cv::Rect& region,
                                const std::string& tool);

// The tip offset that puts the tip at tip_px, for a band detected as `band` (calibration step).
double tipOffsetWidths(const ToolCandidate& band, const cv::Point2d& tip_px);

MarkerDetectorParams readMarkerFile(const std::filesystem::path& path);  // throws lapar::Error
void writeMarkerFile(const std::filesystem::path& path, const MarkerDetectorParams& params);

class ColourMarkerDetector : public ToolDetector {
 public:
  explicit ColourMarkerDetector(MarkerDetectorParams params);
  std::vector<ToolCandidate> detect(const cv::Mat& bgr, const cv::Rect& search_px = {}) override;
  std::string name() const override { return "marker"; }
  std::vector<std::string> tools() const override;
  const MarkerDetectorParams& params() const { return params_; }

 private:
  MarkerDetectorParams params_;
  cv::Mat small_, hsv_, mask_, labels_, stats_, centroids_;
};

}  // namespace lapar
