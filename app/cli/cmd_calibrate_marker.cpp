// `lapar calibrate marker`: the colour-marker detector's calibration step (thesis ch. IV). One
// instrument's band colour (an H-S range) is sampled from a rectangle on the band in one frame,
// and the tip's offset beyond the band from where the tip is in that frame. The result is
// checked by finding the band with it, then merged into a marker file for `lapar track
// --detector FILE` (the other instruments' entries are kept), written beside it and renamed
// over it, so a failed run never leaves a half-written file.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "app/cli/cli_util.h"
#include "app/cli/commands.h"
#include "app/editor/marker_picker.h"
#include "app/session/marker_calibration.h"
#include "media/error.h"
#include "media/frame_source.h"
#include "tracking/tools/marker_detector.h"

namespace lapar {
namespace {

struct MarkerArgs {
  std::string input, tool, band, tip, output, ui_map;
  int64_t frame = 0;
  double width_mm = 0;
};

cv::Mat readFrame(const std::string& input, int64_t index) {
  auto source = openFrameSource(input);
  int64_t last = -1;
  while (auto frame = source->read()) {
    if (frame->index == index) return frame->image.clone();
    last = frame->index;
  }
  throw Error(input + ": --frame " + std::to_string(index) +
              " is past its end (its last frame is " + std::to_string(last) + ")");
}

// The marker file to update: the one at `path`, or a new one. A file there that is not a
// marker file is not overwritten.
MarkerDetectorParams existingOrNew(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) return {};
  try {
    return readMarkerFile(path);
  } catch (const Error& e) {
    throw Error(std::string(e.what()) +
                " (--output is updated in place: give a marker file or a new name; nothing was "
                "written)");
  }
}

void writeBeside(const std::filesystem::path& path, const MarkerDetectorParams& params) {
  // The same extension: it chooses YAML or XML.
  const auto tmp = path.parent_path() / (path.stem().string() + ".tmp" + path.extension().string());
  writeMarkerFile(tmp, params);
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw Error(path.string() + ": cannot replace the file (" + ec.message() + ")");
  }
}

// The window (marker_picker.h): each pick is calibrated at once, and the result shown.
MarkerCalibration pickInWindow(const MarkerArgs& args, const MarkerDetectorParams& params) {
  auto source = openFrameSource(args.input);
  const PickCheck check = [&](const MarkerPick& p) {
    try {
      const MarkerCalibration c =
          calibrateMarker(p.image, p.frame, p.band, p.tip, args.tool, args.width_mm, params);
      return PickCheckResult{true, c.summary(), c.band.box_px, c.tipAt()};
    } catch (const Error& e) {
      return PickCheckResult{false, e.what(), {}, {}};
    }
  };
  const auto pick = pickMarker(*source, args.frame, args.tool, check, {.ui_map = args.ui_map});
  if (!pick) throw Error("cancelled in the window: nothing was written");
  return calibrateMarker(pick->image, pick->frame, pick->band, pick->tip, args.tool, args.width_mm,
                         params);
}

int runMarker(const MarkerArgs& args) {
  if (args.frame < 0) throw UsageError("--frame: expected a frame index from 0");
  if (!(args.width_mm >= 0)) throw UsageError("--width-mm: expected a width in mm (0: unknown)");
  if (!args.tip.empty() && args.band.empty())
    throw UsageError("--tip needs --band (without both, a window asks for them)");
  // Before any window: a file that would not be updated is refused at once.
  const MarkerDetectorParams params = existingOrNew(args.output);
  MarkerCalibration c;
  if (args.band.empty()) {
    c = pickInWindow(args, params);
  } else {
    const cv::Rect region = parseRect("--band", args.band);
    std::optional<cv::Point2d> tip;
    if (!args.tip.empty()) {
      const auto xy = parseNumbers("--tip", args.tip, 2, 2);
      tip = cv::Point2d(xy[0], xy[1]);
    }
    c = calibrateMarker(readFrame(args.input, args.frame), args.frame, region, tip, args.tool,
                        args.width_mm, params);
  }
  writeBeside(args.output, c.params);
  std::printf("%s: %s%s\n", c.colour.tool.c_str(), c.summary().c_str(),
              c.tip_set     ? ""
              : c.had_entry ? " (no tip given: the offset it had)"
                            : " (no tip given: the band's end; give one to place the tip)");
  // The same settings in a lesson's units (docs/LESSONS.md, an instrument's "detector").
  const MarkerColour& own = c.colour;
  char width[48] = "";
  if (own.width_mm > 0) std::snprintf(width, sizeof(width), ", \"width_mm\": %.4g", own.width_mm);
  std::printf(
      "lesson detector: {\"type\": \"marker\", \"hue_deg\": [%d, %d], \"saturation\": "
      "[%.4f, %.4f], \"min_value\": %.4f, \"tip_offset_widths\": %.4f%s}\n",
      2 * own.hue_lo, 2 * own.hue_hi, own.sat_lo / 255.0, own.sat_hi / 255.0, own.val_lo / 255.0,
      own.tip_offset_widths, width);
  std::string tools;
  for (const MarkerColour& m : c.params.markers) tools += (tools.empty() ? "" : ", ") + m.tool;
  std::fprintf(stderr, "wrote %s (%s)\n", args.output.c_str(), tools.c_str());
  return 0;
}

}  // namespace

CommandRunner addCalibrateMarkerCommand(CLI::App& calibrate) {
  auto args = std::make_shared<MarkerArgs>();
  CLI::App* cmd = calibrate.add_subcommand(
      "marker",
      "Colour-marker calibration: sample an instrument's band colour from a rectangle on the "
      "band and the tip's offset beyond it, into a marker file for `lapar track --detector`");
  cmd->add_option("--input,-i", args->input, "Video, image sequence or camera")->required();
  cmd->add_option("--frame", args->frame, "The frame to sample (index from 0; default 0)");
  cmd->add_option("--tool", args->tool, "The instrument that wears the band: left, right, ...")
      ->required();
  cmd->add_option("--band", args->band,
                  "x,y,w,h: a rectangle inside the band in that frame (its pixels); without it, "
                  "a window shows the video to drag the rectangle and click the tip in");
  cmd->add_option("--tip", args->tip,
                  "x,y: where the tip is in that frame; sets how far beyond the band it lies "
                  "(without it, the file's offset for this instrument is kept, or 0)");
  cmd->add_option("--width-mm", args->width_mm,
                  "The band's true width across the shaft, for monocular depth (0: unknown)");
  cmd->add_option("--output,-o", args->output,
                  "Marker file (.yml or .xml); an existing one keeps its other instruments")
      ->required();
  cmd->add_option("--ui-map", args->ui_map,
                  "Tests: the window writes where the frame lies and the pick's state here (JSON)");
  return [cmd, args]() -> int { return cmd->parsed() ? runMarker(*args) : -1; };
}

}  // namespace lapar
