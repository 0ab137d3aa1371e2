#pragma once
// The colour-marker calibration step (thesis ch. IV): one instrument's band colour sampled from
// a rectangle on the band in one frame, checked by finding the band with it, and the tip's
// offset beyond the band from where the tip is in that frame. `lapar calibrate marker` (its
// command line and its window) and the lesson editor's instruments use it.
//
// Expected usage:
//   MarkerCalibration c = calibrateMarker(frame, 12, band_rect, tip, "left", 5.0, params);
//   writeMarkerFile(path, c.params);   // or c.colour into a lesson's marker detector
//
// It does NOT read videos or write files.

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>
#include <optional>
#include <string>

#include "tracking/tools/marker_detector.h"
#include "tracking/tools/tool_detector.h"

namespace lapar {

struct MarkerCalibration {
  MarkerDetectorParams params;  // the ones given, with this instrument's entry replaced
  MarkerColour colour;          // this instrument's
  ToolCandidate band;           // found with no offset: its tip_px is the band's distal end
  bool had_entry = false;       // the params had this instrument
  bool tip_set = false;         // the offset is this run's, from a tip it was shown
  // Where the offset puts the tip in the frame.
  cv::Point2d tipAt() const;
  // "hue 50-70, saturation 90-255, value from 40; band 10,20,30,12 px, 12.0 px wide; tip ...".
  std::string summary() const;
};

// The colour sampled from `region` of the frame (BGR), merged into `params` (what this run does
// not measure is kept from the instrument's old entry; width_mm > 0 replaces its width), checked
// by finding the band under the region, and the tip's offset from `tip` when given. Throws
// lapar::Error saying what is wrong (region or tip outside the frame, too few coloured pixels, a
// colour that finds nothing there, its largest patch elsewhere, or far more than the band).
MarkerCalibration calibrateMarker(const cv::Mat& frame, int64_t index, const cv::Rect& region,
                                  const std::optional<cv::Point2d>& tip, const std::string& tool,
                                  double width_mm, MarkerDetectorParams params);

std::string rectText(const cv::Rect& r);  // "x,y,w,h"
std::string rectText(const cv::Rect2d& r);

}  // namespace lapar
