#include "app/session/lesson_session.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "app/report/metrics_output.h"
#include "app/report/metrics_report.h"
#include "app/session/lesson_detectors.h"
#include "app/session/overlay_clip.h"
#include "app/session/tip_depth.h"
#include "app/session/tip_export.h"
#include "lesson/format/lesson_loader.h"
#include "media/error.h"
#include "media/ffmpeg/image_io.h"
#include "tracking/anchor/frame_pyramid.h"
#include "tracking/stereo/calibration.h"
#include "tracking/tools/tool_tracker.h"

namespace lapar {
namespace {

HandAssignment handsOf(const Lesson& lesson) {
  HandAssignment hands;
  for (const Instrument& i : lesson.instruments)
    (i.hand == Hand::kLeft ? hands.left : hands.right) = i.id;
  hands.right_dominant = lesson.dominant_hand == Hand::kRight;
  return hands;
}

std::string withSuffix(const std::filesystem::path& video, const std::string& suffix) {
  return (video.parent_path() / (video.stem().string() + suffix)).string();
}

// A trained detector looks for tips of the size it was trained on: it sees the frame itself.
bool tracksToolsAtFullSize(const Lesson& lesson) {
  const DetectorSettings* settings = lessonDetectorSettings(lesson);
  return settings && std::holds_alternative<ModelDetectorSettings>(*settings);
}

PlayerOptions playerOptions(const LessonDepth& depth) {
  PlayerOptions options;
  if (!depth.calibration.empty()) {
    options.unit = LengthUnit::kMillimetre;
    options.has_depth = true;
  }
  return options;
}

}  // namespace

LessonPictures::LessonPictures() = default;
LessonPictures::~LessonPictures() = default;

const ImageSource& LessonPictures::picture(const PictureRequest& r) {
  const std::string path = r.media->path.string();
  if (const auto* video = std::get_if<VideoOverlay>(&r.overlay->content)) {
    Clip& clip = clips_[r.overlay->id];
    if (clip.showing != r.showing) {
      ClipPlayback playback;
      playback.start_us = static_cast<int64_t>(video->start_s * 1e6);
      playback.loop = video->loop;
      clip.decoder = OverlayClip::open(path, playback);
      clip.showing = r.showing;
    }
    return clip.decoder->at(r.play_us);
  }
  auto it = images_.find(path);
  if (it == images_.end()) {
    ImageSource image;
    image.key = "lesson-image:" + path;
    image.revision = 1;
    image.rgba = readImage(path, PixelFormat::kRgba8);
    it = images_.emplace(path, std::move(image)).first;
  }
  return it->second;
}

ScriptedKeys::ScriptedKeys(const std::string& text) {
  const auto& names = lessonKeyNames();
  std::stringstream list(text);
  std::string press;
  while (std::getline(list, press, ',')) {
    const size_t eq = press.find('=');
    char* end = nullptr;
    const double t_s = eq == std::string::npos ? -1 : std::strtod(press.c_str(), &end);
    if (eq == std::string::npos || end != press.c_str() + eq || !(t_s >= 0))
      throw UsageError("--keys '" + press + "': expected SECONDS=KEY, e.g. 2.5=space");
    const std::string key = press.substr(eq + 1);
    if (std::find(names.begin(), names.end(), key) == names.end())
      throw UsageError("--keys '" + press + "': unknown key \"" + key +
                       "\" (a..z, 0..9, space, enter, left, right, f1..f12, ...)");
    presses_.emplace_back(static_cast<int64_t>(std::llround(t_s * 1e6)), key);
  }
  std::stable_sort(presses_.begin(), presses_.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
}

std::vector<std::string> ScriptedKeys::due(int64_t t_us) {
  std::vector<std::string> keys;
  for (; next_ < presses_.size() && presses_[next_].first <= t_us; ++next_)
    keys.push_back(presses_[next_].second);
  return keys;
}

LessonOutputs lessonOutputsBeside(const std::filesystem::path& video) {
  return {withSuffix(video, "_tips.csv"), withSuffix(video, "_metrics.json"),
          withSuffix(video, "_report.html")};
}

LessonSession::LessonSession(const std::filesystem::path& lesson_dir, cv::Size frame,
                             const LessonOutputs& outputs, TrackerMethod anchors,
                             const LessonDepth& depth)
    : lesson_(readLesson(lesson_dir)),
      frame_size_(frame),
      outputs_(outputs),
      method_(anchors),
      reference_(readImage(lesson_.reference_image.path, PixelFormat::kBgr8)),
      player_(lesson_, frame, playerOptions(depth)),
      views_(frame) {
  if (!lesson_.instruments.empty()) {
    tools_ = std::make_unique<ToolTracker>(lessonToolDetector(lesson_, reference_.size()));
    tools_at_full_size_ = tracksToolsAtFullSize(lesson_);
    for (const Instrument& i : lesson_.instruments)
      tool_ids_[i.hand == Hand::kLeft ? "left" : "right"] = i.id;
  }
  startDepth(depth);  // before the tips file: a depth it cannot give leaves an old one alone
  if (!outputs_.tips_csv.empty()) {
    tips_.open(outputs_.tips_csv, std::ios::binary | std::ios::trunc);
    if (!tips_) throw Error("cannot write " + outputs_.tips_csv.string());
    tips_ << kTipsCsvHeader;
  }
  startAnchors();
}

LessonSession::~LessonSession() = default;

void addLessonDepthOptions(CLI::App* command, LessonDepth& depth) {
  command->add_option("--calibration", depth.calibration,
                      "A one-camera calibration (lapar calibrate) for the video: the tips, HUD, "
                      "metrics and report in mm, from the lesson's marker bands' width_mm");
  command->add_option("--marker-width-mm", depth.marker_width_mm,
                      "With --calibration: every instrument's band (or shaft) width in mm, "
                      "instead of the lesson's");
  command->add_option("--stereo", depth.stereo,
                      "side-by-side: the video holds both views (left shown and tracked); "
                      "--calibration is then the stereo pair's, and the tips are triangulated");
}

StreamInfo shownView(const StreamInfo& input, bool side_by_side) {
  StreamInfo view = input;
  if (side_by_side) view.width = input.width / 2;
  return view;
}

void LessonSession::startDepth(const LessonDepth& depth) {
  if (!(depth.marker_width_mm >= 0))
    throw UsageError("--marker-width-mm must be a width in mm above 0");
  if (depth.marker_width_mm > 0 && depth.calibration.empty())
    throw UsageError("--marker-width-mm needs --calibration (the camera's focal length)");
  if (!depth.stereo.empty() && depth.stereo != "side-by-side")
    throw UsageError("--stereo '" + depth.stereo + "': expected side-by-side");
  if (!depth.stereo.empty() && depth.calibration.empty())
    throw UsageError(
        "--stereo needs --calibration CALIB.yml (the stereo pair's, as `lapar "
        "calibrate --right` writes)");
  if (depth.calibration.empty()) return;
  const std::string where = "--calibration " + depth.calibration + ": ";
  if (!tools_) throw UsageError(where + "the lesson has no instruments to give millimetres for");
  tracks_.unit = LengthUnit::kMillimetre;
  tracks_.has_depth = true;
  if (!depth.stereo.empty()) return startStereoDepth(depth);
  TipLocator::Settings widths = monoDepthSettings(depth.marker_width_mm, tools_->detector());
  if (!knowsAWidth(widths))
    throw UsageError(where +
                     "one camera gives millimetres only from the apparent width of something "
                     "of known width: give the lesson's marker detectors their band's "
                     "\"width_mm\" (`lapar calibrate marker --width-mm` prints it), or "
                     "--marker-width-mm (the band's, or the shaft's diameter)");
  camera_ = cameraForFrames(depth.calibration, frame_size_);
  const bool scaled_tools = !tools_at_full_size_ && views_.scaled();
  depth_ = monoTipDepth(*camera_, std::move(widths), scaled_tools ? views_.size() : frame_size_);
}

void LessonSession::startStereoDepth(const LessonDepth& depth) {
  std::optional<bool> pair;
  try {
    pair = isStereoCalibration(depth.calibration);
  } catch (const Error&) {
    // unreadable: stereoTipDepth says why, with the file
  }
  if (pair && !*pair)
    throw UsageError("--calibration " + depth.calibration +
                     ": one camera's calibration, but --stereo needs the pair's (M1 D1 M2 D2 R "
                     "T, as `lapar calibrate --right` writes)");
  // Rectified at the views' own size: the tips are found at full size too.
  depth_ = stereoTipDepth(depth.calibration,
                          monoDepthSettings(depth.marker_width_mm, tools_->detector()), frame_size_,
                          lessonToolDetector(lesson_, reference_.size()));
  tools_at_full_size_ = true;
  camera_ = depth_->locator().leftCamera();
  camera_->width = frame_size_.width;
  camera_->height = frame_size_.height;
  right_views_.emplace(frame_size_);
}

void LessonSession::startAnchors() {
  anchors_ = createAnchorTracker(method_);
  for (const AnchorSpec& spec : lesson_.anchors) anchors_->addAnchor(spec, reference_);
}

SceneState LessonSession::track(const Frame& frame, const Frame* right) {
  SceneState scene;
  scene.pts_us = frame.pts_us;
  scene.frame_index = frame.index;
  scene.intrinsics = camera_;
  const bool scaled_tools = tools_ && !tools_at_full_size_;
  const TrackingView& view = views_.of(frame, scaled_tools);
  if (!lesson_.anchors.empty()) scene.anchors = views_.toFrame(anchors_->update(view.frame));
  if (!tools_) return scene;
  const cv::Mat bgr = scaled_tools ? view.bgr : views_.fullBgr(frame);
  std::vector<ToolState> tools = tools_->update(bgr, frame.pts_us);
  if (depth_) {  // in the view's pixels, as tracked
    const cv::Mat right_bgr = right && right_views_ ? right_views_->fullBgr(*right) : cv::Mat();
    depth_->locate(tools, *tools_, bgr, right_bgr);
  }
  if (scaled_tools) tools = views_.toFrame(std::move(tools));
  for (ToolState& tool : tools) {
    const auto id = tool_ids_.find(tool.id);
    if (id == tool_ids_.end()) continue;  // a hand the lesson has no instrument for
    tool.id = id->second;
    scene.tools.push_back(std::move(tool));
  }
  return scene;
}

void LessonSession::recordTips(const SceneState& scene) {
  const double t_s = scene.pts_us / 1e6;
  for (const ToolState& t : scene.tools) {
    const bool visible = t.visibility == ToolVisibility::kVisible;
    // In millimetres a tip without them (carried, no band width seen) is not a sample.
    if (!depth_)
      trackOf(t.id).samples.push_back({t_s, {t.tip_px.x, t.tip_px.y, 0}, visible});
    else
      trackOf(t.id).samples.push_back(
          {t_s, t.tip_mm.value_or(cv::Point3d()), visible && t.tip_mm.has_value()});
    tips_ << tipCsvRow(scene.frame_index, t_s, t);  // a no-op without outputs
  }
}

void LessonSession::report(const PlayerFrame& out) {
  for (const std::string& notice : out.notices)
    std::fprintf(stderr, "lapar: notice: %s/%s\n", lesson_.dir.c_str(), notice.c_str());
  if (!out.step_changed) return;
  const double t_s = out.draw.pts_us / 1e6;
  const std::string by = out.advanced_by.empty() ? "" : " (" + out.advanced_by + ")";
  if (out.step.finished)
    std::fprintf(stderr, "lesson: finished at %.2f s%s\n", t_s, by.c_str());
  else
    std::fprintf(stderr, "lesson: step %d/%zu \"%s\" at %.2f s%s\n", out.step.index + 1,
                 lesson_.steps.size(), out.step.id.c_str(), t_s, by.c_str());
}

DrawList LessonSession::frame(const Frame& frame, const std::vector<std::string>& keys,
                              const Frame* right) {
  last_scene_ = track(frame, right);
  recordTips(last_scene_);
  return play(last_scene_, PlayerInput{keys});
}

DrawList LessonSession::hold(int64_t pts_us, const std::vector<std::string>& keys) {
  SceneState scene = last_scene_;
  scene.pts_us = std::max(pts_us, last_scene_.pts_us);
  return play(scene, PlayerInput{keys, true});
}

DrawList LessonSession::play(const SceneState& scene, const PlayerInput& input) {
  PlayerFrame out = player_.update(scene, input);
  for (const PictureRequest& r : out.pictures)
    std::get<QuadItem>(out.draw.items[r.item]).image = pictures_.picture(r);
  if (out.reacquire_anchors) startAnchors();
  report(out);
  step_ = out.step;
  return std::move(out.draw);
}

ToolTrack& LessonSession::trackOf(const std::string& tool) {
  for (ToolTrack& t : tracks_.tools)
    if (t.tool == tool) return t;
  tracks_.tools.push_back({tool, {}});
  return tracks_.tools.back();
}

void LessonSession::writeOutputs() {
  if (outputs_.tips_csv.empty()) return;
  tips_.flush();
  std::vector<StepSpan> steps;
  for (const PlayedStep& p : player_.playedSteps())
    if (p.t_end_s > p.t_start_s) steps.push_back({p.id, p.t_start_s, p.t_end_s});
  MotionSettings settings;
  settings.image_size = frame_size_;
  tracks_.source = outputs_.tips_csv.string();
  const RunMetrics run = analyzeRun(tracks_, steps, settings, handsOf(lesson_));
  const std::string source = outputs_.tips_csv.string();
  writeTextFile(outputs_.metrics_json, metricsJson(run, source).dump(2) + "\n");
  const ReferenceBands* bands = lesson_.reference_bands ? &*lesson_.reference_bands : nullptr;
  writeTextFile(outputs_.report_html, metricsReportHtml(run, source, bands, {}));
  std::fprintf(stderr, "wrote %s, %s, %s\n", outputs_.tips_csv.c_str(),
               outputs_.metrics_json.c_str(), outputs_.report_html.c_str());
}

}  // namespace lapar
