#pragma once
// Instrument tip tracks as the motion metrics read them, and the two CSV files they come from:
//   lapar's own (`lapar track --tips`):
//     frame,t_s,tool,x_px,y_px,x_mm,y_mm,z_mm,state,confidence
//     state is visible / occluded / out_of_view; empty mm columns when uncalibrated.
//   the generic one: t_s,tool,x,y[,z] with the length unit given separately (mm, px or m; m is
//     converted to mm). Empty x,y mean "not detected".
// Columns are found by name. Errors (lapar::Error) say file:line:column and what was expected.
// Also: steps.csv (`step,t_start_s,t_end_s`), the lesson steps a run is divided into.
// Does NOT order, merge or clean samples (motion_analyzer.h does, and reports what it did).

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "tracking/motion/motion_types.h"

namespace lapar {

struct TipSample {
  double t_s = 0;
  cv::Point3d p;         // in the track set's unit; z = 0 without depth
  bool visible = true;   // false: the tip was not seen (p is meaningless)
};

struct ToolTrack {
  std::string tool;
  std::vector<TipSample> samples;  // file order
};

struct TrackSet {
  std::string source;  // file name, for messages
  LengthUnit unit = LengthUnit::kPixel;
  bool has_depth = false;
  std::vector<ToolTrack> tools;  // in order of first appearance
  std::vector<std::string> notes;  // what the reader decided (e.g. "pixels: no mm columns")
};

// How the generic CSV's lengths are given (lapar's CSV states its own units).
enum class InputUnits { kAuto, kMillimetre, kPixel, kMetre };
InputUnits parseInputUnits(const std::string& text);  // "mm" | "px" | "m"; throws UsageError

// lapar's CSV: kAuto takes millimetres when every visible row has them, else pixels; kPixel and
// kMillimetre force one (kMillimetre fails on a row without them); kMetre is an error.
// The generic CSV needs its unit (kAuto is an error).
TrackSet readTracksCsv(const std::filesystem::path& path, InputUnits units);
TrackSet parseTracksCsv(const std::string& text, const std::string& source, InputUnits units);

struct StepSpan {
  std::string id;
  double t_start_s = 0, t_end_s = 0;
};
std::vector<StepSpan> readStepsCsv(const std::filesystem::path& path);
std::vector<StepSpan> parseStepsCsv(const std::string& text, const std::string& source);

}  // namespace lapar
