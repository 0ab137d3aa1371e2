#pragma once
// The live motion-metric HUD as DrawList items: a clock panel (elapsed time, current step), one
// panel per instrument (path length, speed with a sparkline of the last 10 s, idle %,
// smoothness), and an out-of-view warning banner. Values are coloured against reference bands
// (green within, amber acceptable, red outside, white without a band). Sizes follow the frame
// height (designed at 1080p, legible at 720p); panels sit in a screen corner or at an anchor
// point that the caller has already carried into the frame. Pure and GL-free: call every frame
// with the analyser's live values.
// Does NOT compute metrics (tracking/motion/motion_analyzer.h) or draw (render/Compositor does).

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "lesson/draw/draw_list.h"
#include "lesson/player/reference_bands.h"
#include "tracking/motion/motion_analyzer.h"

namespace lapar {

enum class HudCorner { kTopLeft, kTopRight, kBottomLeft, kBottomRight };

struct HudConfig {
  HudCorner corner = HudCorner::kTopLeft;
  // When set, the HUD's top-left corner sits here (frame pixels), e.g. an anchor's position.
  std::optional<cv::Point2f> anchor_px;
  std::vector<std::string> tools;  // the instruments shown, in order; empty = all
  std::string dominant;            // this tool is labelled "dominant"
  double idle_speed = 5;           // unit / s: the sparkline's idle line
  bool show_clock = true, show_path = true, show_speed = true, show_idle = true;
  bool show_smoothness = true, show_out_of_view = true;
  double out_of_view_after_s = 0.3;  // warn once a tool has been unseen this long
  float opacity = 1;                 // e.g. fading with a lost anchor
  float scale = 1;                   // on top of the frame-height scale
};

// Appends the HUD to `out` (items in frame pixels).
void appendHud(const LiveMetrics& live, LengthUnit unit, const ReferenceBands* bands,
               const HudConfig& config, cv::Size frame, DrawList& out);

// The colour a band status is shown in.
Color hudColor(BandStatus status);

// "02:35", "1:02:35".
std::string formatClock(double seconds);

}  // namespace lapar
