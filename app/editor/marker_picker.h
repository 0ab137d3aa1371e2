#pragma once
// MarkerPicker: the window of `lapar calibrate marker` when no --band is given. It shows the
// video's frames; the user drags a rectangle inside an instrument's colour band and clicks the
// tip. Each change is checked at once by the caller's function (the band found with the colour
// sampled there, and where the tip falls; or why not) and the result is drawn over the frame,
// so a bad pick is seen and redone before anything is written.
//
//   mouse drag: the band rectangle; click: the tip; Right / Left arrows: next / previous frame;
//   Enter: accept (once the check passes); Esc or closing the window: cancel.
//
// Expected usage:
//   auto pick = pickMarker(*source, first_frame, "left", check, {});
//   if (pick) ... write the marker file ...
//
// It does NOT sample colours or write files itself (the check and the caller do).

#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace lapar {

class FrameSource;

struct MarkerPick {
  int64_t frame = 0;
  cv::Mat image;  // that frame (BGR)
  cv::Rect band;
  std::optional<cv::Point2d> tip;
};

// What the check found: usable or not, the line to show, and where it places the band and tip.
struct PickCheckResult {
  bool ok = false;
  std::string message;
  cv::Rect2d band_found;
  std::optional<cv::Point2d> tip_found;
};
using PickCheck = std::function<PickCheckResult(const MarkerPick&)>;

struct PickerOptions {
  std::filesystem::path ui_map;  // tests: the view's placement and the pick's state, as JSON
};

// Runs the window until the user accepts (the pick) or cancels (nullopt). Throws lapar::Error
// when there is no display or the video has no frame `first_frame`.
std::optional<MarkerPick> pickMarker(FrameSource& source, int64_t first_frame,
                                     const std::string& tool, const PickCheck& check,
                                     const PickerOptions& options);

}  // namespace lapar
