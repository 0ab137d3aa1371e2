// LessonPlayer without GL: every trigger type, the player's keys, pause (the lesson clock and
// clips stop), step fades, anchored content fading while its anchor is lost, and each overlay
// type's items. Lessons are parsed from JSON (media checked by a fake probe: a 640x360
// reference frame, 4 s clips) and played on a 640x360 frame, so screen-fixed content keeps its
// reference-frame coordinates.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "lesson/format/lesson_loader.h"
#include "lesson/player/lesson_player.h"
#include "lesson/player/model_placement.h"
#include "tests/lesson/lesson_fixture.h"

namespace lapar {
namespace {

using nlohmann::json;
constexpr int64_t kFrameUs = 33'333;  // 30 fps

const cv::Size kFrame = test::kExampleReferenceSize;

Lesson lessonFrom(const json& body, const std::string& name) {
  const auto dir = test::scratchDir("LessonPlayer." + name);
  for (const char* file : {"reference.png", "clips/demo.mp4", "images/a.png", "models/m.glb"})
    test::writeText(dir / file, "");
  json j = {{"lapar_lesson", 1}, {"title", "Test"}, {"reference_image", "reference.png"}};
  j.update(body);
  const LessonLoadResult r = parseLesson(j.dump(), dir, test::FakeProbe{});
  std::string problems;
  for (const auto& p : r.problems) problems += p.toString() + "\n";
  if (!r.ok()) throw std::runtime_error(problems);
  return *r.lesson;
}

json keySteps(int n) {
  json steps = json::array();
  for (int i = 0; i < n; ++i)
    steps.push_back({{"id", "s" + std::to_string(i)}, {"title", "Step " + std::to_string(i)}});
  return steps;
}

SceneState sceneAt(int64_t pts_us) {
  SceneState s;
  s.pts_us = pts_us;
  return s;
}

ToolState tool(const std::string& id, cv::Point2d tip, bool visible = true) {
  ToolState t;
  t.id = id;
  t.tip_px = tip;
  t.visibility = visible ? ToolVisibility::kVisible : ToolVisibility::kOutOfView;
  t.confidence = visible ? 1 : 0;
  return t;
}

AnchorState anchor(const std::string& id, AnchorStatus status, cv::Matx33d h) {
  AnchorState a;
  a.id = id;
  a.status = status;
  a.reference_to_frame = h;
  a.confidence = hasPose(status) ? 1 : 0;
  return a;
}

cv::Matx33d shift(double dx, double dy) { return {1, 0, dx, 0, 1, dy, 0, 0, 1}; }

// Plays frames at 30 fps from t_us while t_us < to_us, calling scene(t) for each; returns the
// last frame, with advanced_by saying what ended a step during these frames (if any).
template <typename SceneFn>
PlayerFrame playUntil(LessonPlayer& player, int64_t& t_us, int64_t to_us, SceneFn scene) {
  PlayerFrame out;
  std::string advanced_by;
  for (; t_us < to_us; t_us += kFrameUs) {
    out = player.update(scene(t_us));
    if (!out.advanced_by.empty()) advanced_by = out.advanced_by;
  }
  out.advanced_by = advanced_by;
  return out;
}

PlayerFrame playUntil(LessonPlayer& player, int64_t& t_us, int64_t to_us) {
  return playUntil(player, t_us, to_us, sceneAt);
}

PlayerFrame press(LessonPlayer& player, int64_t& t_us, const std::string& key) {
  PlayerFrame out = player.update(sceneAt(t_us), PlayerInput{{key}});
  t_us += kFrameUs;
  return out;
}

const TextItem* findText(const PlayerFrame& f, const std::string& text) {
  for (const auto& item : f.draw.items)
    if (const auto* t = std::get_if<TextItem>(&item); t && t->utf8 == text) return t;
  return nullptr;
}

std::vector<const PolylineItem*> polylines(const PlayerFrame& f) {
  std::vector<const PolylineItem*> out;
  for (const auto& item : f.draw.items)
    if (const auto* p = std::get_if<PolylineItem>(&item)) out.push_back(p);
  return out;
}

TEST(LessonPlayer, KeyTriggerAndPlayerKeysMoveBetweenSteps) {
  const Lesson lesson = lessonFrom({{"steps", keySteps(3)}}, "Keys");
  LessonPlayer player(lesson, kFrame);
  int64_t t = 0;
  PlayerFrame f = playUntil(player, t, 500'000);
  EXPECT_EQ(f.step.id, "s0");
  f = press(player, t, "space");  // the default trigger
  EXPECT_EQ(f.step.id, "s1");
  EXPECT_TRUE(f.step_changed);
  EXPECT_EQ(f.advanced_by, "key space");
  f = press(player, t, "x");  // not a trigger of s1
  EXPECT_EQ(f.step.id, "s1");
  f = press(player, t, "left");
  EXPECT_EQ(f.step.id, "s0");
  f = press(player, t, "left");  // stays on the first step
  EXPECT_EQ(f.step.id, "s0");
  press(player, t, "right");
  press(player, t, "right");
  f = press(player, t, "right");
  EXPECT_TRUE(f.step.finished);
  EXPECT_NE(findText(f, "Lesson complete"), nullptr);
  f = press(player, t, "left");  // back into the last step
  EXPECT_FALSE(f.step.finished);
  EXPECT_EQ(f.step.id, "s2");
}

TEST(LessonPlayer, TimeTriggerRunsOnTheLessonClockAndStopsWhilePaused) {
  json steps = keySteps(2);
  steps[0]["advance"] = {{"type", "time"}, {"after_s", 2.0}};
  const Lesson lesson = lessonFrom({{"steps", steps}}, "Time");
  LessonPlayer player(lesson, kFrame);
  int64_t t = 0;
  playUntil(player, t, 1'000'000);
  PlayerFrame f = press(player, t, "p");
  EXPECT_TRUE(f.step.paused);
  f = playUntil(player, t, 5'000'000);
  EXPECT_EQ(f.step.id, "s0") << "paused for 4 s: the step's clock stood still";
  EXPECT_NEAR(f.step.lesson_s, 1.0, 0.05);
  press(player, t, "p");
  f = playUntil(player, t, 5'800'000);
  EXPECT_EQ(f.step.id, "s0");
  f = playUntil(player, t, 6'200'000);
  EXPECT_EQ(f.step.id, "s1");
  EXPECT_EQ(f.advanced_by, "time 2 s");
}

json clipStep(bool loop) {
  json steps = keySteps(1);
  steps[0]["overlays"] = {{{"id", "clip"}, {"type", "video"}, {"src", "clips/demo.mp4"},
                           {"rect", {10, 10, 160, 90}}, {"loop", loop}, {"rate", 2.0},
                           {"start_s", 1.0}, {"show_from_s", 0.5}}};
  return steps;
}

const PictureRequest* clipRequest(const PlayerFrame& f) {
  return f.pictures.empty() ? nullptr : &f.pictures.front();
}

TEST(LessonPlayer, ClipsPlayOnTheLessonClockWithStartRateAndLoop) {
  const Lesson lesson = lessonFrom({{"steps", clipStep(true)}}, "ClipLoop");
  LessonPlayer player(lesson, kFrame);
  int64_t t = 0;
  PlayerFrame f = playUntil(player, t, 400'000);
  EXPECT_EQ(clipRequest(f), nullptr) << "shown from 0.5 s";
  f = playUntil(player, t, 1'500'000);
  ASSERT_NE(clipRequest(f), nullptr);
  const auto& r = *clipRequest(f);
  EXPECT_EQ(r.media->src, "clips/demo.mp4");
  ASSERT_TRUE(std::holds_alternative<QuadItem>(f.draw.items[r.item]));
  // Shown for ~1 s at rate 2 from 1 s: clip time ~3 s of the 4 s clip.
  EXPECT_NEAR(r.clip_us / 1e6, 3.0, 0.1);
  f = playUntil(player, t, 2'500'000);
  // ~2 s shown -> 1 + 4 = 5 s unwrapped, looped back to start_s over 3 s: ~2 s.
  EXPECT_NEAR(clipRequest(f)->play_us / 1e6, 5.0, 0.1);
  EXPECT_NEAR(clipRequest(f)->clip_us / 1e6, 2.0, 0.1);
  press(player, t, "p");
  const int64_t paused_clip = clipRequest(playUntil(player, t, 4'000'000))->clip_us;
  EXPECT_EQ(clipRequest(playUntil(player, t, 4'500'000))->clip_us, paused_clip)
      << "the clip stops with the lesson clock";
}

TEST(LessonPlayer, ClipWithoutLoopHoldsItsEnd) {
  const Lesson lesson = lessonFrom({{"steps", clipStep(false)}}, "ClipHold");
  LessonPlayer player(lesson, kFrame);
  int64_t t = 0;
  const PlayerFrame f = playUntil(player, t, 4'000'000);
  ASSERT_NE(clipRequest(f), nullptr);
  EXPECT_EQ(clipRequest(f)->clip_us, 4'000'000);
}

TEST(LessonPlayer, StepChangeFadesTheOldStepOutAndTheNewOneIn) {
  json steps = keySteps(2);
  steps[0]["overlays"] = {{{"type", "text"}, {"text", "first"}, {"at", {10, 10}}}};
  steps[1]["overlays"] = {{{"type", "text"}, {"text", "second"}, {"at", {10, 10}}}};
  const Lesson lesson = lessonFrom({{"steps", steps}}, "Fades");
  LessonPlayer player(lesson, kFrame);
  int64_t t = 0;
  PlayerFrame f = playUntil(player, t, 1'000'000);
  ASSERT_NE(findText(f, "first"), nullptr);
  EXPECT_FLOAT_EQ(findText(f, "first")->color.a, 1.0f);
  press(player, t, "space");
  f = playUntil(player, t, t + 5 * kFrameUs);  // ~0.17 s into the 0.3 s fade
  ASSERT_NE(findText(f, "first"), nullptr);
  ASSERT_NE(findText(f, "second"), nullptr);
  EXPECT_GT(findText(f, "first")->color.a, 0.2f);
  EXPECT_LT(findText(f, "first")->color.a, 0.8f);
  EXPECT_NEAR(findText(f, "first")->color.a + findText(f, "second")->color.a, 1.0f, 0.01f);
  f = playUntil(player, t, t + 10 * kFrameUs);
  EXPECT_EQ(findText(f, "first"), nullptr);
  EXPECT_FLOAT_EQ(findText(f, "second")->color.a, 1.0f);
}

TEST(LessonPlayer, AnchoredContentFollowsItsAnchorAndFadesWhileLost) {
  json steps = keySteps(1);
  steps[0]["overlays"] = {{{"type", "outline"}, {"anchor", "plate"}, {"shape", "polyline"},
                           {"points", {{100, 100}, {200, 100}}}, {"width_px", 4}}};
  const Lesson lesson = lessonFrom(
      {{"anchors", {{{"id", "plate"}, {"rect", {50, 50, 300, 200}}}}}, {"steps", steps}},
      "Anchor");
  LessonPlayer player(lesson, kFrame);
  AnchorStatus status = AnchorStatus::kAcquiring;
  cv::Matx33d h = shift(30, -20);
  auto scene = [&](int64_t t) {
    SceneState s = sceneAt(t);
    s.anchors.push_back(anchor("plate", status, h));
    return s;
  };
  int64_t t = 0;
  PlayerFrame f = playUntil(player, t, 500'000, scene);
  EXPECT_TRUE(polylines(f).empty()) << "never placed before the anchor is found";
  status = AnchorStatus::kTracking;
  f = playUntil(player, t, 1'000'000, scene);
  ASSERT_EQ(polylines(f).size(), 1u);
  EXPECT_NEAR(polylines(f)[0]->points[0].x, 130, 1e-3);
  EXPECT_NEAR(polylines(f)[0]->points[0].y, 80, 1e-3);
  EXPECT_FLOAT_EQ(polylines(f)[0]->color.a, 1.0f);
  status = AnchorStatus::kLost;
  h = shift(500, 500);  // a lost anchor's model must not be used
  f = playUntil(player, t, t + 3 * kFrameUs, scene);
  ASSERT_EQ(polylines(f).size(), 1u);
  EXPECT_LT(polylines(f)[0]->color.a, 0.6f);
  EXPECT_NEAR(polylines(f)[0]->points[0].x, 130, 1e-3) << "fades where it was last seen";
  f = playUntil(player, t, t + 4 * kFrameUs, scene);
  EXPECT_TRUE(polylines(f).empty()) << "gone within 0.2 s";
  status = AnchorStatus::kReacquired;
  h = shift(10, 10);
  f = playUntil(player, t, t + 10 * kFrameUs, scene);
  ASSERT_EQ(polylines(f).size(), 1u);
  EXPECT_NEAR(polylines(f)[0]->points[0].x, 110, 1e-3);
  EXPECT_FLOAT_EQ(polylines(f)[0]->color.a, 1.0f);
}

json targetLesson(const std::string& target_anchor, double hold_s) {
  json steps = keySteps(2);
  steps[0]["advance"] = {
      {"type", "tip_in_target"}, {"target", "mark"}, {"tool", "right"}, {"hold_s", hold_s}};
  json target = {{"id", "mark"}, {"point", {320, 180}}, {"radius", 20}};
  json body = {{"instruments", {{{"id", "right"}, {"hand", "right"}}}},
               {"targets", {target}},
               {"steps", steps}};
  if (!target_anchor.empty()) {
    body["targets"][0]["anchor"] = target_anchor;
    body["anchors"] = {{{"id", target_anchor}, {"rect", {200, 100, 240, 160}}}};
  }
  return body;
}

TEST(LessonPlayer, TipInTargetFiresAfterStayingHoldSeconds) {
  const Lesson lesson = lessonFrom(targetLesson("", 1.0), "TipHold");
  LessonPlayer player(lesson, kFrame);
  cv::Point2d tip(100, 100);
  auto scene = [&](int64_t t) {
    SceneState s = sceneAt(t);
    s.tools.push_back(tool("right", tip));
    return s;
  };
  int64_t t = 0;
  playUntil(player, t, 500'000, scene);
  tip = {325, 185};  // inside
  PlayerFrame f = playUntil(player, t, 1'200'000, scene);
  tip = {400, 180};  // out again after 0.7 s: the hold restarts
  f = playUntil(player, t, 1'500'000, scene);
  tip = {315, 175};
  f = playUntil(player, t, 2'400'000, scene);
  EXPECT_EQ(f.step.id, "s0");
  f = playUntil(player, t, 2'600'000, scene);
  EXPECT_EQ(f.step.id, "s1");
  EXPECT_EQ(f.advanced_by, "tip right in target mark for 1 s");
}

TEST(LessonPlayer, TipInAnchoredTargetNeedsTheAnchor) {
  const Lesson lesson = lessonFrom(targetLesson("plate", 0.0), "TipAnchored");
  LessonPlayer player(lesson, kFrame);
  AnchorStatus status = AnchorStatus::kLost;
  auto scene = [&](int64_t t) {
    SceneState s = sceneAt(t);
    s.anchors.push_back(anchor("plate", status, shift(100, 0)));
    s.tools.push_back(tool("right", {420, 180}));  // on the target as carried by the anchor
    return s;
  };
  int64_t t = 0;
  PlayerFrame f = playUntil(player, t, 1'000'000, scene);
  EXPECT_EQ(f.step.id, "s0") << "the target's place is unknown while its anchor is lost";
  status = AnchorStatus::kTracking;
  f = playUntil(player, t, t + kFrameUs, scene);
  EXPECT_EQ(f.step.id, "s1");
}

TEST(LessonPlayer, MetricTriggerFiresWhenTheLiveValueIsReached) {
  json steps = keySteps(2);
  steps[0]["advance"] = {{"type", "metric"}, {"metric", "path_length"}, {"tool", "right"},
                         {"at_least", 200}};
  const Lesson lesson = lessonFrom(
      {{"instruments", {{{"id", "right"}, {"hand", "right"}}}}, {"steps", steps}}, "Metric");
  LessonPlayer player(lesson, kFrame);
  auto scene = [&](int64_t t) {
    SceneState s = sceneAt(t);
    s.tools.push_back(tool("right", {100 + 200.0 * t / 1e6, 100}));  // 200 px/s
    return s;
  };
  int64_t t = 0;
  PlayerFrame f = playUntil(player, t, 700'000, scene);
  EXPECT_EQ(f.step.id, "s0");
  f = playUntil(player, t, 1'600'000, scene);
  EXPECT_EQ(f.step.id, "s1");
  EXPECT_EQ(f.advanced_by, "metric path_length");
}

TEST(LessonPlayer, AllOutOfViewFiresAfterHoldSeconds) {
  json steps = keySteps(2);
  steps[0]["advance"] = {{"type", "all_out_of_view"}, {"hold_s", 1.0}};
  const Lesson lesson = lessonFrom({{"instruments", {{{"id", "left"}, {"hand", "left"}},
                                                     {{"id", "right"}, {"hand", "right"}}}},
                                    {"steps", steps}},
                                   "OutOfView");
  LessonPlayer player(lesson, kFrame);
  bool left_visible = true;
  auto scene = [&](int64_t t) {
    SceneState s = sceneAt(t);
    s.tools.push_back(tool("left", {100, 100}, left_visible));
    s.tools.push_back(tool("right", {200, 100}, false));
    return s;
  };
  int64_t t = 0;
  PlayerFrame f = playUntil(player, t, 2'000'000, scene);
  EXPECT_EQ(f.step.id, "s0") << "the left tool is still in view";
  left_visible = false;
  f = playUntil(player, t, 2'900'000, scene);
  EXPECT_EQ(f.step.id, "s0");
  f = playUntil(player, t, 3'100'000, scene);
  EXPECT_EQ(f.step.id, "s1");
}

TEST(LessonPlayer, HudKeyHidesTheHudAndReacquireIsReported) {
  const Lesson lesson = lessonFrom(
      {{"instruments", {{{"id", "right"}, {"hand", "right"}}}},
       {"overlays", {{{"type", "hud"}, {"widgets", {"clock"}}}}},
       {"steps", keySteps(1)}},
      "Hud");
  PlayerOptions options;
  options.show_instructions = false;
  LessonPlayer player(lesson, kFrame, options);
  int64_t t = 0;
  PlayerFrame f = playUntil(player, t, 1'000'000);
  EXPECT_FALSE(f.draw.items.empty());
  f = press(player, t, "h");
  EXPECT_FALSE(f.step.hud_visible);
  f = playUntil(player, t, t + 12 * kFrameUs);
  EXPECT_TRUE(f.draw.items.empty()) << "faded out";
  f = press(player, t, "r");
  EXPECT_TRUE(f.reacquire_anchors);
  EXPECT_FALSE(player.update(sceneAt(t)).reacquire_anchors);
}

TEST(LessonPlayer, HudsAreDrawnOverTheScenesGuidance) {
  json steps = keySteps(1);
  steps[0]["overlays"] = {{{"type", "outline"}, {"shape", "circle"}, {"center", {320, 180}},
                           {"radius_px", 50}}};
  const Lesson lesson = lessonFrom(
      {{"instruments", {{{"id", "right"}, {"hand", "right"}}}},
       {"overlays", {{{"type", "hud"}, {"widgets", {"clock"}}}}},  // listed first
       {"steps", steps}},
      "HudOnTop");
  PlayerOptions options;
  options.show_instructions = false;
  LessonPlayer player(lesson, kFrame, options);
  int64_t t = 0;
  const PlayerFrame f = playUntil(player, t, 1'000'000);
  ASSERT_GE(f.draw.items.size(), 2u);
  EXPECT_TRUE(std::holds_alternative<PolylineItem>(f.draw.items[0])) << "the outline first";
  EXPECT_FALSE(std::holds_alternative<PolylineItem>(f.draw.items.back())) << "the HUD last";
}

TEST(LessonPlayer, OutlinesScaleDashAndAnimate) {
  json steps = keySteps(1);
  steps[0]["overlays"] = {
      {{"type", "outline"}, {"shape", "circle"}, {"center", {320, 180}}, {"radius_px", 50},
       {"dash_px", 10}, {"gap_px", 5}, {"animation", "marching_dashes"}, {"period_s", 1.0}},
      {{"type", "outline"}, {"shape", "arrow"}, {"from", {10, 10}}, {"to", {110, 10}},
       {"head_px", 20}}};
  const Lesson lesson = lessonFrom({{"steps", steps}}, "Outline");
  PlayerOptions options;
  options.show_instructions = false;
  LessonPlayer player(lesson, {1280, 720}, options);  // twice the reference frame
  int64_t t = 0;
  PlayerFrame f = playUntil(player, t, 1'250'000);
  const auto lines = polylines(f);
  ASSERT_EQ(lines.size(), 3u);  // circle, arrow shaft, arrow head
  EXPECT_TRUE(lines[0]->closed);
  EXPECT_NEAR(lines[0]->points[0].x, (320 + 50 + 0.5) * 2 - 0.5, 1e-3);
  EXPECT_FLOAT_EQ(lines[0]->dash_px, 20);
  EXPECT_FLOAT_EQ(lines[0]->width_px, 6);
  // 0.25 period after the 1 s point: a quarter of dash + gap, in frame pixels.
  EXPECT_NEAR(std::fmod(-lines[0]->dash_offset_px, 30.0f), 7.5f, 1.2f);
  EXPECT_EQ(lines[2]->points.size(), 3u);
  EXPECT_NEAR(lines[2]->points[1].x, (110 + 0.5) * 2 - 0.5, 1e-3);
}

TEST(LessonPlayer, TargetsImagesAndModels) {
  json steps = keySteps(1);
  steps[0]["overlays"] = {
      {{"type", "target"}, {"target", "mark"}, {"animation", "pulse"}},
      {{"type", "image"}, {"src", "images/a.png"}, {"rect", {0, 0, 64, 64}}},
      {{"type", "model_3d"}, {"src", "models/m.glb"}, {"at", {100, 100}}, {"anchor", "plate"}}};
  const Lesson lesson = lessonFrom(
      {{"anchors", {{{"id", "plate"}, {"rect", {50, 50, 300, 200}}}}},
       {"targets", {{{"id", "mark"}, {"rect", {300, 160, 40, 40}}}}},
       {"steps", steps}},
      "Targets");
  PlayerOptions options;
  options.show_instructions = false;
  LessonPlayer player(lesson, kFrame, options);
  auto scene = [](int64_t t) {
    SceneState s = sceneAt(t);
    s.anchors.push_back(anchor("plate", AnchorStatus::kTracking, cv::Matx33d::eye()));
    return s;
  };
  int64_t t = 0;
  PlayerFrame f = player.update(scene(t));
  EXPECT_TRUE(f.notices.empty());
  t += kFrameUs;
  f = playUntil(player, t, 1'000'000, scene);
  ASSERT_EQ(f.draw.items.size(), 4u);  // target fill, border, image, model
  const auto& fill = std::get<QuadItem>(f.draw.items[0]);
  EXPECT_EQ(fill.image.rgba.type(), CV_8UC4);
  EXPECT_NEAR(fill.corners[0].x, 299.5, 1e-3);
  EXPECT_EQ(f.pictures.size(), 1u);
  EXPECT_EQ(f.pictures[0].item, 2u);
  // The model stands on the plate at reference pixel (100, 100): with the reference frame as
  // the current one, its origin projects there, and its glTF up points at the camera.
  const auto& model = std::get<ModelItem>(f.draw.items[3]);
  EXPECT_NE(model.file.find("models/m.glb"), std::string::npos);
  const cv::Vec4f origin = model.model_to_camera * cv::Vec4f(0, 0, 0, 1);
  const cv::Vec3d px = model.camera_matrix * cv::Vec3d(origin[0], origin[1], origin[2]);
  EXPECT_NEAR(px[0] / px[2], 100, 1e-3);
  EXPECT_NEAR(px[1] / px[2], 100, 1e-3);
  EXPECT_NEAR(origin[2], kReferenceDepthMm, 1e-3);
  EXPECT_LT((model.model_to_camera * cv::Vec4f(0, 1, 0, 0))[2], 0) << "up, towards the camera";
  EXPECT_EQ(f.pictures[0].media->src, "images/a.png");
}

TEST(LessonPlayer, ModelsOnAToolFollowItsTipAndFadeWhenItLeaves) {
  json steps = keySteps(1);
  steps[0]["overlays"] = {{{"type", "model_3d"}, {"src", "models/m.glb"}, {"tool", "right"}}};
  const Lesson lesson = lessonFrom(
      {{"instruments", {{{"id", "right"}, {"hand", "right"}}}}, {"steps", steps}}, "ToolModel");
  PlayerOptions options;
  options.show_instructions = false;
  LessonPlayer player(lesson, kFrame, options);
  bool visible = true;
  auto scene = [&](int64_t t) {
    SceneState s = sceneAt(t);
    s.tools.push_back(tool("right", {200 + 100.0 * t / 1e6, 150}, visible));
    return s;
  };
  int64_t t = 0;
  PlayerFrame f = playUntil(player, t, 1'000'000, scene);
  ASSERT_EQ(f.draw.items.size(), 1u);
  const auto& model = std::get<ModelItem>(f.draw.items[0]);
  const cv::Vec4f origin = model.model_to_camera * cv::Vec4f(0, 0, 0, 1);
  const cv::Vec3d px = model.camera_matrix * cv::Vec3d(origin[0], origin[1], origin[2]);
  const double tip_x = 200 + 100.0 * (t - kFrameUs) / 1e6;  // the last frame's tip
  EXPECT_NEAR(px[0] / px[2], tip_x, 1e-2);
  EXPECT_NEAR(px[1] / px[2], 150, 1e-2);
  EXPECT_NEAR(origin[2], 100, 1e-3) << "the default assumed depth";
  // The right hand's shaft comes from the top-right corner: up the shaft is up and right.
  const cv::Vec4f shaft = model.model_to_camera * cv::Vec4f(0, 0, 0.01f, 0);
  EXPECT_GT(shaft[0], 0);
  EXPECT_LT(shaft[1], 0);
  EXPECT_LT(shaft[2], 0) << "rising towards the camera";
  // Out of view: it fades out where it was, then is not drawn.
  visible = false;
  f = playUntil(player, t, t + 2 * kFrameUs, scene);
  ASSERT_EQ(f.draw.items.size(), 1u);
  EXPECT_LT(std::get<ModelItem>(f.draw.items[0]).opacity, 1.0f);
  f = playUntil(player, t, t + 1'000'000, scene);
  EXPECT_TRUE(f.draw.items.empty());
}

TEST(LessonPlayer, TipTrailFollowsTheToolAndPlayedStepsAreRecorded) {
  const Lesson lesson = lessonFrom(
      {{"instruments", {{{"id", "right"}, {"hand", "right"}}}},
       {"overlays", {{{"type", "tip_trail"}, {"tool", "right"}, {"length_s", 1.0}}}},
       {"steps", keySteps(2)}},
      "Trail");
  PlayerOptions options;
  options.show_instructions = false;
  options.record_metrics = true;
  LessonPlayer player(lesson, kFrame, options);
  auto scene = [](int64_t t) {
    SceneState s = sceneAt(t);
    s.tools.push_back(tool("right", {100 + 100.0 * t / 1e6, 200}));
    return s;
  };
  int64_t t = 0;
  PlayerFrame f = playUntil(player, t, 2'000'000, scene);
  const auto lines = polylines(f);
  ASSERT_GE(lines.size(), 2u);
  float min_x = 1e9f;
  for (const auto* l : lines)
    for (const auto& p : l->points) min_x = std::min(min_x, p.x);
  EXPECT_NEAR(min_x, 100 + 100 * 1.0, 5) << "only the last second";
  f = player.update(scene(t), PlayerInput{{"space"}});
  const auto played = player.playedSteps();
  ASSERT_EQ(played.size(), 2u);
  EXPECT_EQ(played[0].id, "s0");
  EXPECT_NEAR(played[0].t_end_s, 2.0, 0.05);
  EXPECT_EQ(played[1].id, "s1");
  const RunMetrics run = player.metricsAnalyzer().finish();
  EXPECT_EQ(run.task.tools.size(), 1u);
}

TEST(LessonPlayer, ARepeatedSceneKeepsTheClockGoingButCountsNoTips) {
  json steps = keySteps(2);
  steps[1]["overlays"] = {{{"type", "text"}, {"text", "second"}, {"at", {10, 10}}}};
  const Lesson lesson =
      lessonFrom({{"instruments", {{{"id", "right"}, {"hand", "right"}}}}, {"steps", steps}},
                 "Repeat");
  PlayerOptions options;
  options.record_metrics = true;
  LessonPlayer player(lesson, kFrame, options);
  auto scene = [](int64_t t, double x) {
    SceneState s = sceneAt(t);
    s.tools.push_back(tool("right", {x, 200}));
    return s;
  };
  int64_t t = 0;
  for (; t < 1'000'000; t += kFrameUs) player.update(scene(t, 100 + 100.0 * t / 1e6));
  // A paused video: the last frame shown again while the trainee moves to the next step. Were
  // these counted, the tip would jump 300 px.
  PlayerFrame f = player.update(scene(t, 500), PlayerInput{{"p", "right"}, true});
  for (int i = 0; i < 15; ++i, t += kFrameUs) f = player.update(scene(t, 500), {{}, true});
  EXPECT_TRUE(f.step.paused);
  EXPECT_EQ(f.step.index, 1);
  ASSERT_NE(findText(f, "second"), nullptr);
  EXPECT_FLOAT_EQ(findText(f, "second")->color.a, 1.0f) << "the fade ran on the held frame";
  const RunMetrics run = player.metricsAnalyzer().finish();
  const ToolMetrics* right = run.task.tool("right");
  ASSERT_NE(right, nullptr);
  ASSERT_TRUE((*right)[Metric::kPathLength]);
  EXPECT_LT(*(*right)[Metric::kPathLength], 110);
}

}  // namespace
}  // namespace lapar
