#pragma once
// LessonSession: a lesson played over a video, the part of `lapar render --lesson` (and of a
// live window) between the decoded frame and the compositor. Per frame it tracks the lesson's
// anchors (AnchorTracker, on the lesson's reference image), takes the instruments' tips, plays
// the lesson (LessonPlayer) and supplies its pictures (clips decoded on their own threads,
// images read once). It records the tips as they go and, at the end, writes the training-run
// outputs beside the video: <stem>_tips.csv, <stem>_metrics.json and <stem>_report.html.
//
// Expected usage:
//   LessonSession session(lesson_dir, {width, height});   // throws LessonError on any problem
//   while (frame) compositor.draw(session.frame(*frame, keys));
//   session.writeOutputs(output_video_path);
//
// Instruments: a ToolTracker (the detector type of the lesson's first instrument that names
// one, else shaft geometry; the detectors' own settings) finds the tips; its "left" / "right"
// hands become the lesson's instrument ids. Video wider than 1280 px is tracked at 1280 px
// (TrackingViews); frames need their I420 planes or their BGR image.
// With a one-camera calibration (LessonDepth) each detected tip gets its millimetres from its
// marker band's apparent width (app/session/tip_depth.h), and the HUD, triggers, tips CSV, metrics and
// report are in millimetres; without one, in pixels.
// Does NOT decode the input video, draw or encode.

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <opencv2/core/types.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "app/session/tracking_view.h"
#include "lesson/draw/draw_list.h"
#include "lesson/format/lesson.h"
#include "lesson/player/lesson_player.h"
#include "media/frame.h"
#include "media/frame_source.h"
#include "tracking/anchor/anchor_tracker.h"
#include "tracking/motion/motion_tracks.h"
#include "tracking/stereo/stereo_tips.h"

namespace CLI {
class App;
}

namespace lapar {

class OverlayClip;
class ToolTracker;

// The pictures a LessonPlayer asks for: video overlays' clips (one decoder per showing of an
// overlay, so a step entered again restarts its clip) and still images.
class LessonPictures {
 public:
  LessonPictures();
  ~LessonPictures();
  const ImageSource& picture(const PictureRequest& request);

 private:
  struct Clip {
    int64_t showing = -1;
    std::unique_ptr<OverlayClip> decoder;
  };
  std::map<std::string, Clip> clips_;  // by overlay id
  std::map<std::string, ImageSource> images_;  // by media path
};

// Key presses at given times, for off-screen renders: "2.5=space,6=space" (seconds of the
// output, lesson key names). Throws UsageError naming --keys.
class ScriptedKeys {
 public:
  ScriptedKeys() = default;
  explicit ScriptedKeys(const std::string& text);
  // The keys due by t_us that were not handed out yet.
  std::vector<std::string> due(int64_t t_us);

 private:
  std::vector<std::pair<int64_t, std::string>> presses_;  // by time
  size_t next_ = 0;
};

// Millimetres for the tips: a one-camera calibration for the video's frame size and the bands'
// widths (each marker detector's "width_mm" in the lesson, or one width for all); or, with a
// side-by-side stereo video, a stereo calibration for its views (the left view is shown and
// tracked, the right one triangulates, as `lapar track --stereo` does).
struct LessonDepth {
  std::string calibration;     // empty: pixels
  double marker_width_mm = 0;  // > 0: every instrument's band (or shaft) is this wide
  std::string stereo;          // "" (one view) or "side-by-side"
};
// --calibration, --marker-width-mm and --stereo, for the commands that play a lesson.
void addLessonDepthOptions(CLI::App* command, LessonDepth& depth);
// What a lesson shows of its input: a side-by-side stereo video's left view (half its width).
StreamInfo shownView(const StreamInfo& input, bool side_by_side);

struct LessonOutputs {
  std::filesystem::path tips_csv, metrics_json, report_html;  // all empty: write nothing
};
// The files beside `video`: OUT.mp4 -> OUT_tips.csv, OUT_metrics.json, OUT_report.html.
LessonOutputs lessonOutputsBeside(const std::filesystem::path& video);

class LessonSession {
 public:
  // Throws LessonError for a bad lesson, UsageError / Error for a depth it cannot give.
  LessonSession(const std::filesystem::path& lesson_dir, cv::Size frame,
                const LessonOutputs& outputs, TrackerMethod anchors = TrackerMethod::kLapar,
                const LessonDepth& depth = {});
  ~LessonSession();

  // What to draw over `frame` (its pts_us from the start of the run), `keys` pressed since
  // the previous frame (lesson key names).
  // With stereo depth, `frame` is the left view and `right` the right one (splitSideBySide).
  DrawList frame(const Frame& frame, const std::vector<std::string>& keys = {},
                 const Frame* right = nullptr);
  // What to draw over the previous frame again at pts_us (a paused video): the lesson sees the
  // keys and its fades go on, nothing is tracked or recorded.
  DrawList hold(int64_t pts_us, const std::vector<std::string>& keys = {});
  const StepState& step() const { return step_; }
  const Lesson& lesson() const { return lesson_; }
  // Writes the metrics JSON and the report (the tips CSV is written as frames go).
  void writeOutputs();

 private:
  void startAnchors();
  void startDepth(const LessonDepth& depth);
  void startStereoDepth(const LessonDepth& depth);
  SceneState track(const Frame& frame, const Frame* right);
  void recordTips(const SceneState& scene);
  void report(const PlayerFrame& out);
  DrawList play(const SceneState& scene, const PlayerInput& input);
  ToolTrack& trackOf(const std::string& tool);

  Lesson lesson_;
  cv::Size frame_size_;
  LessonOutputs outputs_;
  TrackerMethod method_;
  cv::Mat reference_;
  std::unique_ptr<AnchorTracker> anchors_;
  std::unique_ptr<ToolTracker> tools_;
  bool tools_at_full_size_ = false;  // a trained detector: not on the 1280-px view
  std::map<std::string, std::string> tool_ids_;  // the tracker's hand -> instrument id
  std::optional<CameraIntrinsics> camera_;       // calibrated: the frames' camera
  std::optional<StereoTips> depth_;              // calibrated: mm in the tracking view
  LessonPlayer player_;
  TrackingViews views_;
  std::optional<TrackingViews> right_views_;  // stereo: the right view's BGR
  LessonPictures pictures_;
  std::ofstream tips_;
  TrackSet tracks_;  // the tips as written, for the run's metrics (pixels or mm)
  SceneState last_scene_;
  StepState step_;
};

}  // namespace lapar
