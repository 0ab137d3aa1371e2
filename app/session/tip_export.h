#pragma once
// The tips CSV that `lapar track --tips` writes and `lapar metrics --tracks` reads: one row per
// frame and instrument, header `frame,t_s,tool,x_px,y_px,x_mm,y_mm,z_mm,state,confidence`;
// positions empty when out of view, millimetres empty when not calibrated.
//
// Expected usage:
//   TipCsvWriter out("tips.csv");
//   out.write(frame_index, t_s, tracker.update(frame));

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "tracking/scene_state.h"

namespace lapar {

inline constexpr const char* kTipsCsvHeader =
    "frame,t_s,tool,x_px,y_px,x_mm,y_mm,z_mm,state,confidence\n";

class TipCsvWriter {
 public:
  explicit TipCsvWriter(const std::string& path);  // throws lapar::Error
  void write(int64_t frame, double t_s, const std::vector<ToolState>& tools);
  void close();  // throws lapar::Error when the data did not reach the disk

 private:
  std::string path_;
  std::ofstream out_;
};

std::string tipCsvRow(int64_t frame, double t_s, const ToolState& tool);

// What `lapar track --tips` tracks and how it turns tips into millimetres.
struct TipTrackOptions {
  std::string input;               // the video (the left view with --right; both halves with
                                   // stereo == "side-by-side")
  std::string detector = "shaft";  // shaft, marker or a file (createToolDetector)
  std::string tips_csv;
  int64_t max_frames = -1;         // < 0: all
  std::string calibration;         // empty: no millimetres
  std::string stereo;              // "" (mono) or "side-by-side"
  std::string right;               // the right view's video (two-stream stereo)
  double marker_width_mm = 0;      // monocular depth from the detection's width (0: none)
};

// Checks the options against each other (UsageError) and the calibration against the input
// (lapar::Error naming the file and what is missing), runs the tip tracker over the input,
// writes tips_csv (mm columns filled where a tip was located) and prints a summary per
// instrument. Returns the exit code (130 when interrupted).
int trackTips(const TipTrackOptions& options);

}  // namespace lapar
