#pragma once
// LessonPlayer: plays a validated Lesson. Each frame it takes the frame's SceneState and the
// keys pressed since the last frame, and returns what to draw (a DrawList in frame pixels) and
// where the lesson stands (step, clock, paused, finished). Steps advance on their triggers
// (lesson/player/lesson_triggers.h) or the player's own keys; overlays fade in and out on a step
// change and while their anchor is lost (guidance is never drawn where it does not belong).
//
// Expected usage, once per frame in time order:
//   LessonPlayer player(lesson, frame_size);
//   PlayerFrame out = player.update(scene, {keys pressed});
//   for (const PictureRequest& r : out.pictures)   // the caller decodes clips and images
//     std::get<QuadItem>(out.draw.items[r.item]).image = media.picture(r);
//   if (out.reacquire_anchors) tracker->reset();
//
// Two clocks: the scene's pts_us (fades, trails, metrics: what the camera shows goes on) and
// the lesson clock, which stops while paused (step times, time triggers, clips, animations).
// Does NOT decode media, track or draw; deterministic for a given sequence of inputs.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "lesson/draw/draw_list.h"
#include "lesson/format/lesson.h"
#include "tracking/motion/motion_analyzer.h"
#include "tracking/scene_state.h"

namespace lapar {

constexpr double kStepFadeS = 0.3;

// The player's own keys, by lesson key name (lessonKeyNames()); they work in every step.
struct PlayerKeys {
  std::vector<std::string> next{"right", "page_down"};
  std::vector<std::string> previous{"left", "page_up"};
  std::string pause = "p", hud = "h", reacquire = "r";
};

struct PlayerOptions {
  PlayerKeys keys;
  LengthUnit unit = LengthUnit::kPixel;  // of the tips the metrics use (mm: tip_mm)
  bool has_depth = false;
  bool record_metrics = false;  // keep the samples so metricsAnalyzer().finish() works
  bool show_instructions = true;  // the step's title and instructions in a bottom panel
};

// Input since the previous frame.
struct PlayerInput {
  std::vector<std::string> keys;  // lesson key names, in the order pressed
  // The previous scene shown again later (a paused video): the clock and fades go on, its tips
  // are not counted twice by the metrics or the trails.
  bool repeat_scene = false;
};

// A picture the caller must supply for a QuadItem of the DrawList.
struct PictureRequest {
  size_t item = 0;                 // index of the QuadItem in PlayerFrame::draw.items
  const Overlay* overlay = nullptr;  // its video or image overlay (points into the Lesson)
  const MediaFile* media = nullptr;
  // Videos: the clip time to show (from the clip's start; start_s, rate and looping applied)
  // and the same time without looping (increasing while the overlay stays up).
  int64_t clip_us = 0, play_us = 0;
  int64_t showing = 0;  // increases each time the overlay appears anew: restart its decoder
};

struct StepState {
  int index = 0;         // into Lesson::steps
  std::string id;
  double lesson_s = 0;   // the lesson clock
  double step_s = 0;     // the lesson clock since the step began
  bool paused = false, finished = false, hud_visible = true;
};

struct PlayerFrame {
  DrawList draw;
  std::vector<PictureRequest> pictures;
  StepState step;
  bool step_changed = false;       // this frame began a step (or finished the lesson)
  std::string advanced_by;         // what ended the previous step: "key space", "time", ...
  bool reacquire_anchors = false;  // the re-acquire key was pressed: the caller resets anchors
  std::vector<std::string> notices;  // one-time messages (e.g. content not rendered yet)
};

// A step as it was played, on the scene clock (for the run's metrics and report).
struct PlayedStep {
  std::string id;
  double t_start_s = 0, t_end_s = 0;
};

class LessonPlayer {
 public:
  // `lesson` must outlive the player. `frame` is the video's size.
  LessonPlayer(const Lesson& lesson, cv::Size frame, const PlayerOptions& options = {});
  ~LessonPlayer();
  LessonPlayer(LessonPlayer&&) noexcept;
  LessonPlayer& operator=(LessonPlayer&&) noexcept;

  PlayerFrame update(const SceneState& scene, const PlayerInput& input = {});

  const MotionAnalyzer& metricsAnalyzer() const;
  // The steps played so far, the current one ending at the latest frame.
  std::vector<PlayedStep> playedSteps() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lapar
