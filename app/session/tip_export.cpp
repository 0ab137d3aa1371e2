#include "app/session/tip_export.h"

#include <cstdio>
#include <map>
#include <optional>

#include "app/session/loop/pipeline.h"
#include "app/session/loop/progress.h"
#include "app/session/tip_depth.h"
#include "media/error.h"
#include "media/frame_source.h"
#include "media/stereo_source.h"
#include "tracking/stereo/calibration.h"
#include "tracking/stereo/stereo_tips.h"
#include "tracking/tools/tool_tracker.h"

namespace lapar {

TipCsvWriter::TipCsvWriter(const std::string& path) : path_(path), out_(path) {
  if (!out_) throw Error("--tips " + path + ": cannot write the file");
  out_ << kTipsCsvHeader;
}

std::string tipCsvRow(int64_t frame, double t_s, const ToolState& tool) {
  char buffer[320];
  int n = std::snprintf(buffer, sizeof(buffer), "%lld,%.6f,%s,", static_cast<long long>(frame),
                        t_s, tool.id.c_str());
  std::string row(buffer, n);
  if (tool.visibility != ToolVisibility::kOutOfView) {
    n = std::snprintf(buffer, sizeof(buffer), "%.3f,%.3f,", tool.tip_px.x, tool.tip_px.y);
    row.append(buffer, n);
  } else {
    row.append(",,");
  }
  if (tool.tip_mm && tool.visibility != ToolVisibility::kOutOfView) {
    n = std::snprintf(buffer, sizeof(buffer), "%.3f,%.3f,%.3f,", tool.tip_mm->x, tool.tip_mm->y,
                      tool.tip_mm->z);
    row.append(buffer, n);
  } else {
    row.append(",,,");
  }
  n = std::snprintf(buffer, sizeof(buffer), "%s,%.3f\n", toString(tool.visibility).c_str(),
                    tool.confidence);
  return row.append(buffer, n);
}

void TipCsvWriter::write(int64_t frame, double t_s, const std::vector<ToolState>& tools) {
  for (const ToolState& t : tools) out_ << tipCsvRow(frame, t_s, t);
}

void TipCsvWriter::close() {
  out_.close();
  if (!out_) throw Error("--tips " + path_ + ": write failed");
}

namespace {

void checkTipOptions(const TipTrackOptions& o) {
  if (!o.stereo.empty() && o.stereo != "side-by-side")
    throw UsageError("--stereo '" + o.stereo + "': expected side-by-side (or --right VIDEO for "
                     "two streams)");
  if (!o.stereo.empty() && !o.right.empty())
    throw UsageError("--stereo side-by-side and --right are two ways to give the right view: "
                     "give one");
  const bool stereo_input = !o.stereo.empty() || !o.right.empty();
  if (stereo_input && o.calibration.empty())
    throw UsageError(std::string(o.right.empty() ? "--stereo" : "--right") +
                     " needs --calibration CALIB.yml (a stereo calibration: M1 D1 M2 D2 R T, "
                     "as `lapar calibrate --right` writes)");
  if (!(o.marker_width_mm >= 0))
    throw UsageError("--marker-width-mm must be a width in mm above 0");
  if (o.marker_width_mm > 0 && o.calibration.empty())
    throw UsageError("--marker-width-mm needs --calibration (the camera's focal length)");
}

// The locator for the calibration, checked against the views' size; nullopt when uncalibrated.
// `tracking` is the tracker's own detector (its marker widths); stereo makes one more for the
// right view.
std::optional<StereoTips> makeLocator(const TipTrackOptions& o, cv::Size view,
                                      const ToolDetector& tracking) {
  if (o.calibration.empty()) return std::nullopt;
  const bool stereo_input = !o.stereo.empty() || !o.right.empty();
  const std::string where = "--calibration " + o.calibration + ": ";
  try {
    if (stereo_input)
      return stereoTipDepth(o.calibration, monoDepthSettings(o.marker_width_mm, tracking), view,
                            createToolDetector(o.detector));
    TipLocator::Settings settings = monoDepthSettings(o.marker_width_mm, tracking);
    const bool widths = knowsAWidth(settings);
    if (isStereoCalibration(o.calibration) && !widths)
      throw UsageError(where + "a stereo calibration, but the input is one view: give the right "
                       "view (--stereo side-by-side or --right VIDEO), or --marker-width-mm for "
                       "monocular depth from the left camera");
    if (!widths)
      throw UsageError(where +
                       "one camera gives millimetres only from the apparent width of "
                       "something of known width: give --marker-width-mm (the marker band's, "
                       "or the shaft's diameter with --detector shaft), or a marker file with "
                       "the bands' widths (`lapar calibrate marker --width-mm`)");
    return monoTipDepth(cameraForFrames(o.calibration, view), std::move(settings), view);
  } catch (const UsageError&) {
    throw;
  } catch (const Error& e) {
    const std::string m = e.what();
    throw Error(m.rfind("--calibration", 0) == 0 ? m : where + m);
  }
}

// Frames (left view, right view or empty) from a mono or stereo input.
class TipInput {
 public:
  explicit TipInput(const TipTrackOptions& o) {
    if (!o.stereo.empty())
      stereo_ = StereoSource::openSideBySide(o.input);
    else if (!o.right.empty())
      stereo_ = StereoSource::openPair(o.input, o.right);
    else
      mono_ = openFrameSource(o.input);
  }
  cv::Size viewSize() const {
    if (stereo_) return {stereo_->width(), stereo_->height()};
    return {mono_->info().width, mono_->info().height};
  }
  int64_t frameCount() const {
    return stereo_ ? stereo_->leftInfo().frame_count : mono_->info().frame_count;
  }
  bool read(Frame& left, cv::Mat& right) {
    if (stereo_) {
      auto pair = stereo_->read();
      if (!pair) return false;
      left = std::move(pair->left);
      right = pair->right.image;
      return true;
    }
    auto frame = mono_->read();
    if (!frame) return false;
    left = std::move(*frame);
    right = cv::Mat();
    return true;
  }
  // A file read as far as it could be says so (a stereo pair stops at its shorter view).
  void warnAboutDecoding(const std::string& input) const {
    if (mono_) lapar::warnAboutDecoding(input, mono_->stats());
  }

 private:
  std::unique_ptr<FrameSource> mono_;
  std::unique_ptr<StereoSource> stereo_;
};

}  // namespace

int trackTips(const TipTrackOptions& o) {
  checkTipOptions(o);
  installInterruptHandler();
  TipInput input(o);
  ToolTracker tracker(createToolDetector(o.detector));
  std::optional<StereoTips> mm = makeLocator(o, input.viewSize(), tracker.detector());
  TipCsvWriter out(o.tips_csv);
  const int64_t total = o.max_frames >= 0 ? o.max_frames : input.frameCount();
  ProgressReporter progress("track tips", total);
  std::map<std::string, int64_t> visible, located;
  int64_t count = 0, first_pts = -1;
  Frame frame;
  cv::Mat right;
  while (!g_interrupted.load() && (o.max_frames < 0 || count < o.max_frames)) {
    if (!input.read(frame, right)) break;
    if (first_pts < 0) first_pts = frame.pts_us;
    std::vector<ToolState> states = tracker.update(frame);
    if (mm) mm->locate(states, tracker, frame.image, right);
    out.write(frame.index, (frame.pts_us - first_pts) / 1e6, states);
    for (const ToolState& s : states) {
      visible[s.id] += s.visibility == ToolVisibility::kVisible;
      located[s.id] += s.tip_mm.has_value();
    }
    progress.update(++count);
  }
  out.close();
  progress.finish(count);
  input.warnAboutDecoding(o.input);
  for (const std::string& id : tracker.params().tools) {
    std::fprintf(stderr, "%s: tip visible in %lld of %lld frames", id.c_str(),
                 static_cast<long long>(visible[id]), static_cast<long long>(count));
    if (mm) std::fprintf(stderr, ", in mm in %lld", static_cast<long long>(located[id]));
    std::fprintf(stderr, "\n");
  }
  if (mm) {
    const StereoTipsStats& s = mm->stats();
    std::fprintf(stderr,
                 "millimetres (%s): %lld from the right view's detection, %lld from row "
                 "correlation, %lld from the width; %lld tips in view not located\n",
                 mm->locator().stereo() ? "stereo" : "mono",
                 static_cast<long long>(s.located_stereo), static_cast<long long>(s.located_ncc),
                 static_cast<long long>(s.located_mono), static_cast<long long>(s.unlocated));
  }
  std::fprintf(stderr, "wrote %lld frames x %zu tools (%s detector) to %s\n",
               static_cast<long long>(count), tracker.params().tools.size(),
               tracker.detector().name().c_str(), o.tips_csv.c_str());
  return g_interrupted.load() ? 130 : 0;
}

}  // namespace lapar
