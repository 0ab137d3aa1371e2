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

#include "app/cli_util.h"
#include "app/commands.h"
#include "app/marker_picker.h"
#include "media/error.h"
#include "media/frame_source.h"
#include "tracking/marker_detector.h"

namespace lapar {
namespace {

struct MarkerArgs {
  std::string input, tool, band, tip, output, ui_map;
  int64_t frame = 0;
  double width_mm = 0;
};

// A band this much larger than the rectangle marked on it is more than the band: the colour
// also covers tissue or the background.
constexpr double kMaxBandToRegion = 20;

std::string rectText(const cv::Rect& r) {
  return std::to_string(r.x) + "," + std::to_string(r.y) + "," + std::to_string(r.width) + "," +
         std::to_string(r.height);
}
std::string rectText(const cv::Rect2d& r) { return rectText(cv::Rect(r)); }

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

// The band that `params` finds for `tool` in the frame, which must be the one under `region`.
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

// One calibration: the colour sampled from `region` of the frame, merged into `params` (this
// instrument's entry replaced; what this run does not measure kept from it), checked by finding
// the band, and the tip's offset from `tip`. Throws lapar::Error saying what is wrong.
struct Calibration {
  MarkerDetectorParams params;
  MarkerColour colour;
  ToolCandidate band;      // found with no offset: its tip_px is the band's distal end
  bool had_entry = false;  // the file had this instrument
  bool tip_set = false;    // the offset is this run's, from a tip it was shown
  cv::Point2d tipAt() const {
    return band.tip_px - cv::Point2d(band.shaft_dir[0], band.shaft_dir[1]) *
                             (colour.tip_offset_widths * band.width_px);
  }
  std::string summary() const {
    char text[256];
    std::snprintf(text, sizeof text,
                  "hue %d-%d, saturation %d-%d, value from %d; band %s px, %.1f px wide; tip %.2f "
                  "band widths beyond it, at %.1f,%.1f",
                  colour.hue_lo, colour.hue_hi, colour.sat_lo, colour.sat_hi, colour.val_lo,
                  rectText(band.box_px).c_str(), band.width_px, colour.tip_offset_widths, tipAt().x,
                  tipAt().y);
    return text;
  }
};

Calibration calibrate(const cv::Mat& frame, int64_t index, const cv::Rect& region,
                      const std::optional<cv::Point2d>& tip, const MarkerArgs& args,
                      MarkerDetectorParams params) {
  const std::string size = std::to_string(frame.cols) + "x" + std::to_string(frame.rows);
  if ((region & cv::Rect(0, 0, frame.cols, frame.rows)) != region || region.area() <= 0)
    throw Error("the band rectangle " + rectText(region) + " is not inside the " + size + " frame");
  if (tip && !cv::Rect2d(0, 0, frame.cols, frame.rows).contains(*tip))
    throw Error("the tip " + std::to_string(tip->x) + "," + std::to_string(tip->y) +
                " is not inside the " + size + " frame");
  Calibration c;
  c.colour = sampleMarkerColour(frame, region, args.tool);
  for (const MarkerColour& old : params.markers)
    if (old.tool == args.tool) {
      c.colour.tip_offset_widths = old.tip_offset_widths;
      c.colour.width_mm = old.width_mm;
      c.had_entry = true;
    }
  if (args.width_mm > 0) c.colour.width_mm = args.width_mm;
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

// The window (marker_picker.h): each pick is calibrated at once, and the result shown.
Calibration pickInWindow(const MarkerArgs& args, const MarkerDetectorParams& params) {
  auto source = openFrameSource(args.input);
  const PickCheck check = [&](const MarkerPick& p) {
    try {
      const Calibration c = calibrate(p.image, p.frame, p.band, p.tip, args, params);
      return PickCheckResult{true, c.summary(), c.band.box_px, c.tipAt()};
    } catch (const Error& e) {
      return PickCheckResult{false, e.what(), {}, {}};
    }
  };
  const auto pick = pickMarker(*source, args.frame, args.tool, check, {.ui_map = args.ui_map});
  if (!pick) throw Error("cancelled in the window: nothing was written");
  return calibrate(pick->image, pick->frame, pick->band, pick->tip, args, params);
}

int runMarker(const MarkerArgs& args) {
  if (args.frame < 0) throw UsageError("--frame: expected a frame index from 0");
  if (!(args.width_mm >= 0)) throw UsageError("--width-mm: expected a width in mm (0: unknown)");
  if (!args.tip.empty() && args.band.empty())
    throw UsageError("--tip needs --band (without both, a window asks for them)");
  // Before any window: a file that would not be updated is refused at once.
  const MarkerDetectorParams params = existingOrNew(args.output);
  Calibration c;
  if (args.band.empty()) {
    c = pickInWindow(args, params);
  } else {
    const cv::Rect region = parseRect("--band", args.band);
    std::optional<cv::Point2d> tip;
    if (!args.tip.empty()) {
      const auto xy = parseNumbers("--tip", args.tip, 2, 2);
      tip = cv::Point2d(xy[0], xy[1]);
    }
    c = calibrate(readFrame(args.input, args.frame), args.frame, region, tip, args, params);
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
