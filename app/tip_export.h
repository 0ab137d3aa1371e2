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

// Runs the tip tracker with `detector` (shaft, marker or a file) over `input`, writing
// tips_csv; prints a summary per instrument. Returns the exit code (130 when interrupted).
int trackTips(const std::string& input, const std::string& detector, const std::string& tips_csv,
              int64_t max_frames);

}  // namespace lapar
