// `lapar track`: follows the anchors of an anchors.json through a video and writes, per frame
// and anchor, its status, confidence and where its point is (tracks.csv), so that anyone can
// evaluate the anchors against their own ground truth; with --tips, it tracks the instrument
// tips and writes them as the tips CSV (app/session/tip_export.h) that `lapar metrics` reads.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <map>

#include "app/cli/commands.h"
#include "app/session/loop/pipeline.h"
#include "app/session/loop/progress.h"
#include "app/session/tip_export.h"
#include "lesson/format/anchor_file.h"
#include "media/error.h"
#include "media/ffmpeg/image_io.h"
#include "media/frame_source.h"
#include "media/geometry.h"
#include "tracking/anchor/anchor_tracker.h"

namespace lapar {
namespace {

struct TrackArgs {
  std::string input, anchors, output, method = "lapar", reference;
  std::string tips, detector = "shaft";
  std::string calibration, stereo, right;
  double marker_width_mm = 0;
  int64_t frames = -1;
};

constexpr const char* kTracksHeader = "frame,t_s,anchor,status,confidence,x_px,y_px\n";

// The reference picture: --reference, or the anchors' reference frame of the video itself.
cv::Mat referenceImage(const TrackArgs& args, int64_t reference_frame) {
  if (!args.reference.empty()) {
    try {
      return readImage(args.reference);  // FFmpeg: the lapar binary has no OpenCV imgcodecs
    } catch (const Error& e) {
      throw Error(std::string("--reference: ") + e.what());
    }
  }
  auto source = openFrameSource(args.input);
  while (auto frame = source->read())
    if (frame->index == reference_frame) return frame->image.clone();
  throw Error(args.anchors + ": /reference_frame: " + std::to_string(reference_frame) +
              " is past the end of " + args.input);
}

std::unique_ptr<AnchorTracker> makeTracker(const TrackArgs& args, const AnchorFile& file,
                                           const cv::Mat& reference) {
  auto tracker = createAnchorTracker(parseTrackerMethod(args.method));
  for (size_t i = 0; i < file.anchors.size(); ++i) {
    try {
      tracker->addAnchor(file.anchors[i], reference);
    } catch (const Error& e) {
      throw Error(file.source + ": /anchors/" + std::to_string(i) + ": " + e.what());
    }
  }
  return tracker;
}

std::string csvRow(const Frame& frame, double t_s, const AnchorState& state,
                   const cv::Point2d& point) {
  char buffer[256];
  int n = std::snprintf(buffer, sizeof(buffer), "%lld,%.6f,%s,%s,%.3f,",
                        static_cast<long long>(frame.index), t_s, state.id.c_str(),
                        toString(state.status).c_str(), state.confidence);
  std::string row(buffer, n);
  if (hasPose(state.status)) {
    const cv::Point2d p = applyHomography(state.reference_to_frame, point);
    n = std::snprintf(buffer, sizeof(buffer), "%.3f,%.3f", p.x, p.y);
    row.append(buffer, n);
  } else {
    row.append(",");
  }
  return row + "\n";
}

int runTrack(const TrackArgs& args) {
  installInterruptHandler();
  const AnchorFile file = readAnchorFile(args.anchors);
  const TrackerMethod method = parseTrackerMethod(args.method);
  const cv::Mat reference = referenceImage(args, file.reference_frame);
  // Anchors are in the reference picture's pixels; check them there.
  checkAnchorsInFrame(file, reference.size());
  auto tracker = makeTracker(args, file, reference);

  std::ofstream out(args.output);
  if (!out) throw Error("--output " + args.output + ": cannot write the file");
  out << kTracksHeader;
  auto source = openFrameSource(args.input);
  const int64_t total = args.frames >= 0 ? args.frames : source->info().frame_count;
  ProgressReporter progress("track", total);
  std::map<std::string, int64_t> tracked;
  int64_t count = 0, first_pts = -1;
  while (!g_interrupted.load() && (args.frames < 0 || count < args.frames)) {
    auto frame = source->read();
    if (!frame) break;
    if (first_pts < 0) first_pts = frame->pts_us;
    const double t_s = (frame->pts_us - first_pts) / 1e6;
    const std::vector<AnchorState> states = tracker->update(*frame);
    for (size_t i = 0; i < states.size(); ++i) {
      out << csvRow(*frame, t_s, states[i], file.anchors[i].region.point);
      tracked[states[i].id] += hasPose(states[i].status);
    }
    progress.update(++count);
  }
  out.close();
  if (!out) throw Error("--output " + args.output + ": write failed");
  progress.finish(count);
  warnAboutDecoding(args.input, source->stats());
  for (const auto& a : file.anchors)
    std::fprintf(stderr, "%s: tracked in %lld of %lld frames\n", a.id.c_str(),
                 static_cast<long long>(tracked[a.id]), static_cast<long long>(count));
  std::fprintf(stderr, "wrote %lld frames x %zu anchors (%s) to %s\n",
               static_cast<long long>(count), file.anchors.size(), toString(method).c_str(),
               args.output.c_str());
  return g_interrupted.load() ? 130 : 0;
}

int runTrackCommand(const TrackArgs& args) {
  if (args.anchors.empty() != args.output.empty())
    throw UsageError("--anchors and --output go together (anchor tracks)");
  if (args.anchors.empty() && args.tips.empty())
    throw UsageError("nothing to track: give --anchors and --output, or --tips, or both");
  if (!args.anchors.empty()) {
    const int code = runTrack(args);
    if (code != 0) return code;
  }
  if (args.tips.empty()) {
    if (!args.calibration.empty() || !args.stereo.empty() || !args.right.empty() ||
        args.marker_width_mm != 0)
      throw UsageError("--calibration, --stereo, --right and --marker-width-mm are for --tips");
    return 0;
  }
  return trackTips({.input = args.input,
                    .detector = args.detector,
                    .tips_csv = args.tips,
                    .max_frames = args.frames,
                    .calibration = args.calibration,
                    .stereo = args.stereo,
                    .right = args.right,
                    .marker_width_mm = args.marker_width_mm});
}

}  // namespace

CommandRunner addTrackCommand(CLI::App& app) {
  auto args = std::make_shared<TrackArgs>();
  CLI::App* cmd = app.add_subcommand(
      "track", "Follow anchors (tracks.csv) and/or instrument tips (tips.csv) through a video");
  cmd->add_option("--input,-i", args->input, "Input video, image sequence or camera")->required();
  cmd->add_option("--anchors", args->anchors,
                  "anchors.json: {\"reference_frame\": 0, \"anchors\": [{\"id\": \"a0\", "
                  "\"point\": [x, y], \"radius\": 40}, {\"id\": \"a1\", \"polygon\": [[x, y], "
                  "...]}]} (optional \"model\": homography, similarity or translation)");
  cmd->add_option("--output,-o", args->output,
                  "tracks.csv: frame,t_s,anchor,status,confidence,x_px,y_px");
  cmd->add_option("--tips", args->tips,
                  "Track the instrument tips into this CSV: "
                  "frame,t_s,tool,x_px,y_px,x_mm,y_mm,z_mm,state,confidence (state visible, "
                  "occluded or out_of_view; mm empty when uncalibrated)");
  cmd->add_option("--detector", args->detector,
                  "Tip detector: shaft (marker-free, default), marker (green band left, blue "
                  "right), or a file: marker colours .yml, `lapar train-detector` model .yml, "
                  "OpenCV cascade .xml");
  cmd->add_option("--calibration", args->calibration,
                  "Camera or stereo calibration (OpenCV YAML/XML: `lapar calibrate`, OpenCV's "
                  "samples, SurgT's M1 D1 M2 D2 R T): fills the tips' x_mm,y_mm,z_mm (left "
                  "camera frame)");
  cmd->add_option("--stereo", args->stereo,
                  "side-by-side: each frame of --input holds the left view in its left half and "
                  "the right view in its right half");
  cmd->add_option("--right", args->right,
                  "The right view's video (two-stream stereo; --input is the left view)");
  cmd->add_option("--marker-width-mm", args->marker_width_mm,
                  "Monocular depth with a one-camera calibration: the true width of what the "
                  "detector measures (marker band, or the shaft's diameter)");
  cmd->add_option("--method", args->method,
                  "lapar (default), thesis (the 2014 thesis's point LK), csrt or kcf");
  cmd->add_option("--reference", args->reference,
                  "The picture the anchors were marked on, when it is not a frame of this video "
                  "(another day's recording); its pixels are the anchors' coordinates");
  cmd->add_option("--frames", args->frames, "Track at most this many frames");
  return [args] { return runTrackCommand(*args); };
}

}  // namespace lapar
