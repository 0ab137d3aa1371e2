#include "lesson/player/lesson_player.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "lesson/draw/hud.h"
#include "lesson/draw/overlay_items.h"
#include "lesson/draw/tip_trail.h"
#include "lesson/player/anchored_overlay.h"
#include "lesson/player/lesson_placement.h"
#include "lesson/player/lesson_triggers.h"
#include "lesson/player/model_placement.h"

namespace lapar {
namespace {

bool listsKey(const std::vector<std::string>& keys, const std::string& key) {
  return std::find(keys.begin(), keys.end(), key) != keys.end();
}

HandAssignment handsOf(const Lesson& lesson) {
  HandAssignment hands;
  for (const Instrument& i : lesson.instruments) (i.hand == Hand::kLeft ? hands.left : hands.right) = i.id;
  hands.right_dominant = lesson.dominant_hand == Hand::kRight;
  return hands;
}

MotionSettings motionSettings(cv::Size frame) {
  MotionSettings settings;
  settings.image_size = frame;
  return settings;
}

// The clip time of a video shown for play_s of lesson time: start_s, rate, then looping (or
// holding the last frame).
std::pair<int64_t, int64_t> clipTimes(const VideoOverlay& video, double play_s) {
  const auto start_us = static_cast<int64_t>(std::llround(video.start_s * 1e6));
  const int64_t play_us = start_us + static_cast<int64_t>(std::llround(play_s * video.rate * 1e6));
  const int64_t duration = video.media.duration_us;
  if (duration <= start_us) return {play_us, play_us};
  if (video.loop) return {start_us + (play_us - start_us) % (duration - start_us), play_us};
  return {std::min(play_us, duration), play_us};
}

// The tip_trail overlay's look in lesson/draw/tip_trail.h's terms (its sizes are at 1080p).
TipTrailStyle trailStyle(const TipTrailOverlay& trail, double frame_px_per_ref_px,
                         cv::Size frame) {
  TipTrailStyle style;
  style.trail_s = trail.length_s;
  style.colors = {{trail.tool, trail.color}};
  const double to_1080p = 1080.0 / std::max(1, frame.height);
  style.line_width_px = static_cast<float>(trail.width_px * frame_px_per_ref_px * to_1080p);
  return style;
}

std::vector<ToolState> toolNamed(const SceneState& scene, const std::string& id) {
  std::vector<ToolState> tools;
  for (const ToolState& t : scene.tools)
    if (t.id == id) tools.push_back(t);
  return tools;
}

HudConfig hudConfig(const HudOverlay& hud, const Lesson& lesson) {
  HudConfig c;
  c.corner = hud.corner;
  c.tools = hud.tools;
  if (const Instrument* d = lesson.dominantInstrument()) c.dominant = d->id;
  c.show_clock = c.show_path = c.show_speed = c.show_idle = false;
  c.show_smoothness = c.show_out_of_view = false;
  for (HudWidget w : hud.widgets) {
    switch (w) {
      case HudWidget::kClock: c.show_clock = true; break;
      case HudWidget::kPath: c.show_path = true; break;
      case HudWidget::kSpeed: c.show_speed = true; break;
      case HudWidget::kIdle: c.show_idle = true; break;
      case HudWidget::kSmoothness: c.show_smoothness = true; break;
      case HudWidget::kOutOfView: c.show_out_of_view = true; break;
    }
  }
  c.out_of_view_after_s = hud.out_of_view_after_s;
  c.scale = static_cast<float>(hud.scale);
  return c;
}

// What the player remembers of one overlay between frames.
struct OverlayState {
  const Overlay* overlay = nullptr;
  int step = -1;  // -1: shown in every step
  bool wanted = false;
  double step_opacity = 0, anchor_opacity = 0;
  std::optional<FrameMapping> last_good;
  double shown_at_s = 0;  // lesson clock when it last appeared
  int64_t showing = 0;
  ImageSource target_fill;  // target overlays
  std::optional<ToolState> tool;  // model_3d overlays on a tool: its last seen tip
};

}  // namespace

struct LessonPlayer::Impl {
  const Lesson& lesson;
  cv::Size frame;
  cv::Matx33d camera_matrix = cv::Matx33d::eye();  // this frame's (calibrated, or from a FOV)
  PlayerOptions options;
  MotionAnalyzer analyzer;
  std::map<std::string, TipTrail> trails;  // by tip_trail overlay id
  std::vector<OverlayState> overlays;
  std::vector<PlayedStep> played;
  std::optional<StepTriggers> triggers;
  StepState step;
  double step_started_s = 0;    // lesson clock
  double step_panel_opacity = 0;
  std::optional<int64_t> last_pts_us;
  double scene_s = 0;

  Impl(const Lesson& l, cv::Size f, const PlayerOptions& o)
      : lesson(l), frame(f), options(o),
        analyzer(o.unit, o.has_depth, motionSettings(f), handsOf(l), o.record_metrics) {
    addOverlays(lesson.overlays, -1);
    for (size_t i = 0; i < lesson.steps.size(); ++i)
      addOverlays(lesson.steps[i].overlays, static_cast<int>(i));
  }

  void addOverlays(const std::vector<Overlay>& list, int step_index) {
    for (const Overlay& o : list) {
      OverlayState s;
      s.overlay = &o;
      s.step = step_index;
      if (const auto* trail = std::get_if<TipTrailOverlay>(&o.content)) {
        const double scale = FrameMapping::screen(lesson.referenceSize(), frame).scaleAt({0, 0});
        trails.emplace(o.id, TipTrail(trailStyle(*trail, scale, frame)));
      }
      if (const auto* t = std::get_if<TargetOverlay>(&o.content))
        if (const LessonTarget* target = lesson.findTarget(t->target))
          s.target_fill = targetFillImage(*t, *target, "lesson-target:" + o.id);
      overlays.push_back(std::move(s));
    }
  }

  void enterStep(int index, PlayerFrame& out) {
    step.index = index;
    step.id = lesson.steps[index].id;
    step.finished = false;
    step_started_s = step.lesson_s;
    step_panel_opacity = 0;
    triggers.emplace(lesson.steps[index]);
    if (!played.empty()) played.back().t_end_s = scene_s;
    played.push_back({step.id, scene_s, scene_s});
    analyzer.beginStep(step.id, scene_s);
    out.step_changed = true;
  }

  void finish(PlayerFrame& out) {
    step.finished = true;
    played.back().t_end_s = scene_s;
    out.step_changed = true;
  }

  void next(PlayerFrame& out) {
    if (step.finished) return;
    if (step.index + 1 < static_cast<int>(lesson.steps.size()))
      enterStep(step.index + 1, out);
    else
      finish(out);
  }

  void handleKeys(const PlayerInput& input, PlayerFrame& out) {
    const PlayerKeys& k = options.keys;
    for (const std::string& key : input.keys) {
      if (key == k.pause) step.paused = !step.paused;
      if (key == k.hud) step.hud_visible = !step.hud_visible;
      if (key == k.reacquire) out.reacquire_anchors = true;
      if (listsKey(k.next, key)) {
        next(out);
        out.advanced_by = "key " + key;
      }
      if (listsKey(k.previous, key)) {
        enterStep(step.finished ? step.index : std::max(0, step.index - 1), out);
        out.advanced_by = "key " + key;
      }
    }
  }

  void checkTriggers(const SceneState& scene, const PlayerInput& input, PlayerFrame& out) {
    if (step.paused || step.finished || out.step_changed) return;
    const LiveMetrics live = analyzer.live();
    const TriggerContext context{lesson, scene, live, input.keys, step.lesson_s - step_started_s,
                                 frame};
    if (auto fired = triggers->check(context)) {
      out.advanced_by = *fired;
      next(out);
    }
  }

  bool wanted(const OverlayState& s) const {
    const Overlay& o = *s.overlay;
    if (s.step >= 0 && (s.step != step.index || step.finished)) return false;
    if (std::holds_alternative<HudOverlay>(o.content) && !step.hud_visible) return false;
    const double t = step.lesson_s - (s.step >= 0 ? step_started_s : 0.0);
    return t >= o.show_from_s && (!o.show_until_s || t < *o.show_until_s);
  }

  void updateState(OverlayState& s, const SceneState& scene, double dt_s, bool first_frame) {
    const bool now = wanted(s);
    if (now && !s.wanted) {
      s.shown_at_s = step.lesson_s;
      ++s.showing;
    }
    s.wanted = now;
    // Content shown from the lesson's first frame is there at once: nothing to fade in from.
    s.step_opacity = first_frame ? (now ? 1.0 : 0.0)
                                 : fadeStep(s.step_opacity, now, dt_s, kStepFadeS);
    if (const auto* m = std::get_if<Model3dOverlay>(&s.overlay->content); m && !m->tool.empty()) {
      // On a tracked tip: shown while the tip is seen (or carried through an occlusion).
      s.last_good = FrameMapping::screen(lesson.referenceSize(), frame);
      const auto tools = toolNamed(scene, m->tool);
      const bool seen = !tools.empty() && tools[0].visibility != ToolVisibility::kOutOfView;
      if (seen) s.tool = tools[0];
      s.anchor_opacity = anchorOpacityStep(s.anchor_opacity, seen, dt_s, kAnchorFadeS);
      return;
    }
    if (s.overlay->anchor.empty()) {
      s.last_good = FrameMapping::screen(lesson.referenceSize(), frame);
      s.anchor_opacity = 1;
      return;
    }
    const auto mapping = currentMapping(s.overlay->anchor, scene, lesson.referenceSize(), frame);
    if (mapping) s.last_good = mapping;
    s.anchor_opacity = anchorOpacityStep(s.anchor_opacity, mapping.has_value(), dt_s, kAnchorFadeS);
  }

  void draw(OverlayState& s, PlayerFrame& out) {
    const float opacity =
        static_cast<float>(s.step_opacity * s.anchor_opacity * s.overlay->opacity);
    if (opacity <= 0 || !s.last_good) return;
    const ItemStyle style{*s.last_good, opacity, step.lesson_s - s.shown_at_s};
    std::visit([&](const auto& content) { drawContent(s, content, style, out); },
               s.overlay->content);
  }

  void drawContent(OverlayState& s, const VideoOverlay& v, const ItemStyle& style,
                   PlayerFrame& out) {
    auto quad = pictureQuad(v.placement, style);
    if (!quad) return;
    PictureRequest r{out.draw.items.size(), s.overlay, &v.media};
    std::tie(r.clip_us, r.play_us) = clipTimes(v, style.time_s);
    r.showing = s.showing;
    out.pictures.push_back(r);
    out.draw.items.push_back(std::move(*quad));
  }
  void drawContent(OverlayState& s, const ImageOverlay& image, const ItemStyle& style,
                   PlayerFrame& out) {
    auto quad = pictureQuad(image.placement, style);
    if (!quad) return;
    PictureRequest r{out.draw.items.size(), s.overlay, &image.media};
    r.showing = s.showing;
    out.pictures.push_back(r);
    out.draw.items.push_back(std::move(*quad));
  }
  void drawContent(OverlayState&, const OutlineOverlay& o, const ItemStyle& style,
                   PlayerFrame& out) {
    appendOutline(o, style, out.draw);
  }
  void drawContent(OverlayState&, const TextOverlay& t, const ItemStyle& style,
                   PlayerFrame& out) {
    appendText(t, style, out.draw);
  }
  void drawContent(OverlayState& s, const HudOverlay& hud, const ItemStyle& style,
                   PlayerFrame& out) {
    HudConfig config = hudConfig(hud, lesson);
    config.opacity = style.opacity;
    config.idle_speed = idleSpeed(motionSettings(frame), options.unit);
    if (hud.at) {
      config.anchor_px = style.mapping.map(*hud.at);
    } else if (const AnchorSpec* a = lesson.findAnchor(s.overlay->anchor)) {
      config.anchor_px = style.mapping.map(a->region.point);
    }
    const ReferenceBands* bands = lesson.reference_bands ? &*lesson.reference_bands : nullptr;
    appendHud(liveOnLessonClock(), options.unit, bands, config, frame, out.draw);
  }
  // The HUD's clock is the lesson's (it stops while paused; it runs without any tip seen).
  LiveMetrics liveOnLessonClock() const {
    LiveMetrics live = analyzer.live();
    live.elapsed_s = step.lesson_s;
    live.step_elapsed_s = step.lesson_s - step_started_s;
    live.step = step.id;
    return live;
  }
  void drawContent(OverlayState& s, const TipTrailOverlay&, const ItemStyle& style,
                   PlayerFrame& out) {
    DrawList items;
    trails.at(s.overlay->id).append(last_pts_us.value_or(0), frame, items);
    for (DrawItem& item : items.items) {
      if (auto* line = std::get_if<PolylineItem>(&item)) line->color.a *= style.opacity;
      out.draw.items.push_back(std::move(item));
    }
  }

  void addTips(const SceneState& scene) {
    for (const OverlayState& s : overlays)
      if (const auto* trail = std::get_if<TipTrailOverlay>(&s.overlay->content))
        trails.at(s.overlay->id).add(scene.pts_us, toolNamed(scene, trail->tool));
  }
  void drawContent(OverlayState& s, const TargetOverlay& t, const ItemStyle& style,
                   PlayerFrame& out) {
    if (const LessonTarget* target = lesson.findTarget(t.target))
      appendTarget(t, *target, s.target_fill, style, out.draw);
  }
  // Where a tool model's shaft comes from (reference px): as given, or the reference frame's
  // top corner on the side of the instrument's hand.
  cv::Point2d shaftFrom(const Model3dOverlay& m) const {
    if (m.shaft_from) return *m.shaft_from;
    for (const Instrument& i : lesson.instruments)
      if (i.id == m.tool && i.hand == Hand::kLeft) return {0, 0};
    return {lesson.referenceSize().width - 1.0, 0};
  }
  // On its anchor's plane, or carried by its tool's tip (lesson/player/model_placement.h); its first
  // animation, if any, plays on the overlay's clock.
  void drawContent(OverlayState& s, const Model3dOverlay& m, const ItemStyle& style,
                   PlayerFrame& out) {
    ModelItem item;
    if (!m.tool.empty()) {
      if (!s.tool) return;
      const cv::Point2f from = style.mapping.map(shaftFrom(m)).value_or(cv::Point2f());
      item.model_to_camera =
          modelOnTool(m, s.tool->tip_px, s.tool->tip_mm, cv::Point2d(from), camera_matrix);
    } else {
      const auto plane = planeToCamera(style.mapping.reference_to_frame, camera_matrix,
                                       lesson.referenceSize(), frame);
      if (!plane) return;
      item.model_to_camera = modelOnPlane(m, *plane, camera_matrix, lesson.referenceSize(), frame);
    }
    item.file = m.media.path.string();
    item.camera_matrix = camera_matrix;
    item.animation = 0;
    item.time_s = style.time_s;
    item.opacity = style.opacity;
    out.draw.items.push_back(std::move(item));
  }

  void drawStepPanel(double dt_s, PlayerFrame& out) {
    step_panel_opacity = fadeStep(step_panel_opacity, true, dt_s, kStepFadeS);
    const float size = std::max(12.0f, frame.height * 0.03f);
    TextItem panel;
    panel.align = TextAlign::kCenter;
    panel.size_px = size;
    panel.padding_px = size * 0.5f;
    panel.color = {1, 1, 1, static_cast<float>(step_panel_opacity)};
    panel.background = {0.05f, 0.07f, 0.1f, 0.62f * static_cast<float>(step_panel_opacity)};
    if (step.finished) {
      panel.utf8 = "Lesson complete";
    } else {
      const LessonStep& s = lesson.steps[step.index];
      panel.utf8 = "Step " + std::to_string(step.index + 1) + "/" +
                   std::to_string(lesson.steps.size()) + ": " + s.title;
      if (!s.instructions.empty()) panel.utf8 += "\n" + s.instructions;
    }
    if (step.paused) panel.utf8 += "\n(paused)";
    const int lines = 1 + static_cast<int>(std::count(panel.utf8.begin(), panel.utf8.end(), '\n'));
    panel.position = {frame.width / 2.0f,
                      frame.height - lines * size * 1.25f - 2 * panel.padding_px - size};
    out.draw.items.push_back(std::move(panel));
  }

  PlayerFrame update(const SceneState& scene, const PlayerInput& input) {
    PlayerFrame out;
    out.draw.pts_us = scene.pts_us;
    const bool first_frame = !last_pts_us;
    const double dt_s = last_pts_us ? std::max<int64_t>(0, scene.pts_us - *last_pts_us) / 1e6 : 0;
    last_pts_us = scene.pts_us;
    scene_s = scene.pts_us / 1e6;
    if (played.empty()) enterStep(0, out);
    handleKeys(input, out);
    if (!step.paused) step.lesson_s += dt_s;
    if (!input.repeat_scene) {
      analyzer.add(scene);
      addTips(scene);
    }
    checkTriggers(scene, input, out);
    if (!step.finished) played.back().t_end_s = scene_s;
    step.step_s = step.lesson_s - step_started_s;
    camera_matrix = scene.intrinsics ? scene.intrinsics->camera_matrix : intrinsicsFromFov(frame);
    for (OverlayState& s : overlays) updateState(s, scene, dt_s, first_frame);
    // HUDs last: guidance in the scene (a 3D model included) must not cover the read-outs.
    for (OverlayState& s : overlays)
      if (!std::holds_alternative<HudOverlay>(s.overlay->content)) draw(s, out);
    for (OverlayState& s : overlays)
      if (std::holds_alternative<HudOverlay>(s.overlay->content)) draw(s, out);
    if (options.show_instructions) drawStepPanel(out.step_changed ? 0 : dt_s, out);
    out.step = step;
    return out;
  }
};

LessonPlayer::LessonPlayer(const Lesson& lesson, cv::Size frame, const PlayerOptions& options)
    : impl_(std::make_unique<Impl>(lesson, frame, options)) {}
LessonPlayer::~LessonPlayer() = default;
LessonPlayer::LessonPlayer(LessonPlayer&&) noexcept = default;
LessonPlayer& LessonPlayer::operator=(LessonPlayer&&) noexcept = default;

PlayerFrame LessonPlayer::update(const SceneState& scene, const PlayerInput& input) {
  return impl_->update(scene, input);
}

const MotionAnalyzer& LessonPlayer::metricsAnalyzer() const { return impl_->analyzer; }

std::vector<PlayedStep> LessonPlayer::playedSteps() const { return impl_->played; }

}  // namespace lapar
