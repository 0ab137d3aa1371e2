// The worked example of docs/LESSONS.md loads with every field, through the real media probe.
#include <gtest/gtest.h>

#include "lesson/format/lesson_loader.h"
#include "tests/lesson/lesson_fixture.h"
#include "tests/support/suite_fixture.h"

namespace lapar {
namespace {

std::string problemsText(const LessonLoadResult& r) {
  std::string text;
  for (const auto& p : r.problems) text += p.toString() + "\n";
  return text;
}

void expectColor(const Color& c, float r, float g, float b, float a) {
  EXPECT_NEAR(c.r, r, 1e-3);
  EXPECT_NEAR(c.g, g, 1e-3);
  EXPECT_NEAR(c.b, b, 1e-3);
  EXPECT_NEAR(c.a, a, 1e-3);
}

class ExampleLesson : public test::SuiteFixture<ExampleLesson> {
 public:
  static void SetUpSuite() {
    // Per process: ctest runs each of this suite's tests as its own process, concurrently.
    const auto dir = test::writeExampleLessonIn(test::suiteScratchDir("LessonLoad.Example"));
    LessonLoadResult r = loadLesson(dir);
    test::require(r.ok(), "the example lesson does not load: " + problemsText(r));
    lesson_ = new Lesson(std::move(*r.lesson));
  }
  static void TearDownTestSuite() { delete lesson_; }
  const Lesson& l() const { return *lesson_; }
  static Lesson* lesson_;
};
Lesson* ExampleLesson::lesson_ = nullptr;

TEST_F(ExampleLesson, Header) {
  ASSERT_NE(lesson_, nullptr);
  EXPECT_EQ(l().version, 1);
  EXPECT_EQ(l().title, "Pattern cutting");
  EXPECT_EQ(l().description, "Cut out the circle marked on the gauze, staying on the line.");
  EXPECT_EQ(l().level, LessonLevel::kBeginner);
  EXPECT_EQ(l().reference_image.src, "reference.png");
  EXPECT_EQ(l().reference_image.path, std::filesystem::canonical(l().dir / "reference.png"));
  EXPECT_EQ(l().referenceSize(), cv::Size(640, 360));
  EXPECT_EQ(l().dir, std::filesystem::canonical(l().dir));
}

TEST_F(ExampleLesson, AnchorsAndTargets) {
  ASSERT_NE(lesson_, nullptr);
  ASSERT_EQ(l().anchors.size(), 2u);
  EXPECT_EQ(l().anchors[0].id, "plate");
  EXPECT_EQ(l().anchors[0].region.shape, RegionShape::kRect);
  EXPECT_EQ(l().anchors[0].region.outline[0], cv::Point2d(159.5, 89.5));
  EXPECT_EQ(l().anchors[1].model, MotionModel::kSimilarity);
  EXPECT_EQ(l().anchors[1].region.point, cv::Point2d(560, 300));
  ASSERT_EQ(l().targets.size(), 2u);
  EXPECT_EQ(l().targets[0].id, "start_mark");
  EXPECT_EQ(l().targets[0].anchor, "plate");
  EXPECT_EQ(l().targets[0].region.shape, RegionShape::kPoint);
  EXPECT_NEAR(boundingBox(l().targets[0].region.outline).width, 36, 0.1);
  EXPECT_EQ(l().targets[1].region.shape, RegionShape::kRect);
  EXPECT_EQ(l().findTarget("tray_zone"), &l().targets[1]);
  EXPECT_EQ(l().findAnchor("tray"), &l().anchors[1]);
  EXPECT_EQ(l().findAnchor("nope"), nullptr);
}

TEST_F(ExampleLesson, InstrumentsAndBands) {
  ASSERT_NE(lesson_, nullptr);
  ASSERT_EQ(l().instruments.size(), 2u);
  ASSERT_TRUE(l().instruments[0].detector && l().instruments[1].detector);
  const auto& marker = std::get<MarkerDetectorSettings>(*l().instruments[0].detector);
  EXPECT_EQ(l().instruments[0].hand, Hand::kLeft);
  EXPECT_EQ(marker.hue_deg, (std::array<double, 2>{200, 240}));
  EXPECT_EQ(marker.saturation, (std::array<double, 2>{0.4, 1}));
  EXPECT_EQ(marker.min_value, 0.2);
  EXPECT_EQ(marker.min_area_px, 30);
  EXPECT_EQ(marker.width_mm, 5);
  const auto& shaft = std::get<ShaftDetectorSettings>(*l().instruments[1].detector);
  EXPECT_EQ(shaft.max_saturation, 0.4);
  EXPECT_EQ(shaft.min_length_px, 60);
  EXPECT_EQ(l().dominant_hand, Hand::kRight);
  EXPECT_EQ(l().dominantInstrument(), &l().instruments[1]);
  ASSERT_TRUE(l().reference_bands.has_value());
  EXPECT_EQ(l().reference_bands->label, "Experts (example values)");
  ASSERT_NE(l().reference_bands->find("cut", "path_length"), nullptr);
  EXPECT_EQ(l().reference_bands->find("cut", "path_length")->good.high, 1500);
}

TEST_F(ExampleLesson, GlobalOverlays) {
  ASSERT_NE(lesson_, nullptr);
  ASSERT_EQ(l().overlays.size(), 2u);
  const Overlay& hud = l().overlays[0];
  EXPECT_EQ(hud.id, "hud");
  EXPECT_EQ(hud.json_path, "/overlays/0");
  const auto& h = std::get<HudOverlay>(hud.content);
  EXPECT_EQ(h.widgets, (std::vector<HudWidget>{HudWidget::kClock, HudWidget::kPath,
                                               HudWidget::kSpeed, HudWidget::kIdle}));
  EXPECT_EQ(h.tools, (std::vector<std::string>{"right", "left"}));
  EXPECT_EQ(h.corner, HudCorner::kTopLeft);
  EXPECT_EQ(h.scale, 0.8);
  EXPECT_FALSE(h.at.has_value());
  const auto& trail = std::get<TipTrailOverlay>(l().overlays[1].content);
  EXPECT_EQ(trail.tool, "right");
  EXPECT_EQ(trail.length_s, 1.5);
  expectColor(trail.color, 1, 215 / 255.f, 0, 1);
  EXPECT_EQ(trail.width_px, 2);
}

TEST_F(ExampleLesson, StepOneVideoTextAndTwoTriggers) {
  ASSERT_NE(lesson_, nullptr);
  ASSERT_EQ(l().steps.size(), 4u);
  const LessonStep& s = l().steps[0];
  EXPECT_EQ(s.id, "watch");
  EXPECT_EQ(s.title, "Watch the demonstration");
  EXPECT_NE(s.instructions.find("Press space"), std::string::npos);
  ASSERT_EQ(s.overlays.size(), 2u);
  const auto& v = std::get<VideoOverlay>(s.overlays[0].content);
  EXPECT_EQ(v.media.src, "clips/demo.mp4");
  EXPECT_EQ(v.media.size, cv::Size(64, 36));
  EXPECT_NEAR(v.media.duration_us, 1'000'000, 100'000);
  EXPECT_EQ(v.placement.rect, cv::Rect2d(432, 8, 200, 112));
  EXPECT_EQ(v.placement.corners[2], cv::Point2d(631.5, 119.5));
  EXPECT_TRUE(v.loop);
  EXPECT_EQ(v.rate, 1.0);
  EXPECT_EQ(s.overlays[0].anchor, "");
  const auto& t = std::get<TextOverlay>(s.overlays[1].content);
  EXPECT_EQ(s.overlays[1].id, "/steps/0/overlays/1");  // no id given: its JSON Pointer
  EXPECT_EQ(t.text, "Press space when ready");
  EXPECT_EQ(t.at, cv::Point2d(320, 330));
  EXPECT_EQ(t.align, TextAlign::kCenter);
  EXPECT_EQ(t.size_px, 20);
  expectColor(t.background, 0, 0, 0, 0x99 / 255.f);
  EXPECT_EQ(t.padding_px, 6);
  ASSERT_EQ(s.advance.size(), 2u);
  EXPECT_EQ(std::get<KeyTrigger>(s.advance[0]).key, "space");
  EXPECT_EQ(std::get<TimeTrigger>(s.advance[1]).after_s, 60);
}

TEST_F(ExampleLesson, StepTwoTargetArrowAndTipTrigger) {
  ASSERT_NE(lesson_, nullptr);
  const LessonStep& s = l().steps[1];
  const auto& target = std::get<TargetOverlay>(s.overlays[0].content);
  EXPECT_EQ(target.target, "start_mark");
  EXPECT_EQ(s.overlays[0].anchor, "plate");  // the target's anchor
  EXPECT_EQ(target.animation, Animation::kPulse);
  EXPECT_EQ(target.period_s, 1.2);
  expectColor(target.fill, 0, 1, 0, 0x40 / 255.f);
  const auto& arrow = std::get<OutlineOverlay>(s.overlays[1].content);
  EXPECT_EQ(arrow.shape, OutlineShape::kArrow);
  EXPECT_EQ(arrow.points, (std::vector<cv::Point2d>{{250, 60}, {305, 108}}));
  EXPECT_EQ(arrow.head_px, 12);
  const auto& tip = std::get<TipInTargetTrigger>(s.advance.at(0));
  EXPECT_EQ(tip.target, "start_mark");
  EXPECT_EQ(tip.tool, "left");
  EXPECT_EQ(tip.hold_s, 1.0);
}

TEST_F(ExampleLesson, StepThreeCircleImageModelAndMetric) {
  ASSERT_NE(lesson_, nullptr);
  const LessonStep& s = l().steps[2];
  const auto& circle = std::get<OutlineOverlay>(s.overlays[0].content);
  EXPECT_EQ(circle.shape, OutlineShape::kCircle);
  EXPECT_EQ(circle.center, cv::Point2d(320, 180));
  EXPECT_EQ(circle.radius_px, 60);
  EXPECT_EQ(circle.dash_px, 12);
  EXPECT_EQ(circle.gap_px, 8);
  EXPECT_EQ(circle.animation, Animation::kMarchingDashes);
  const Overlay& image = s.overlays[1];
  EXPECT_EQ(image.opacity, 0.8);
  EXPECT_EQ(image.show_until_s, 5);
  const auto& im = std::get<ImageOverlay>(image.content);
  EXPECT_EQ(im.media.size, cv::Size(32, 32));
  EXPECT_FALSE(im.placement.rect.has_value());
  EXPECT_EQ(im.placement.corners[1], cv::Point2d(450, 104));
  const auto& model = std::get<Model3dOverlay>(s.overlays[2].content);
  EXPECT_EQ(model.media.src, "models/scissors.glb");
  EXPECT_EQ(model.at, cv::Point2d(420, 200));
  EXPECT_EQ(model.rotation_deg, cv::Vec3d(0, 0, 45));
  const auto& metric = std::get<MetricTrigger>(s.advance.at(0));
  EXPECT_EQ(metric.metric, "path_length");
  EXPECT_EQ(metric.tool, "right");
  EXPECT_EQ(metric.scope, MetricScope::kStep);
  EXPECT_EQ(metric.at_least, 1500);
  EXPECT_FALSE(metric.at_most.has_value());
}

TEST_F(ExampleLesson, StepFourOutlinesAndOutOfView) {
  ASSERT_NE(lesson_, nullptr);
  const LessonStep& s = l().steps[3];
  const auto& polygon = std::get<OutlineOverlay>(s.overlays[0].content);
  EXPECT_EQ(polygon.shape, OutlineShape::kPolygon);
  EXPECT_EQ(polygon.points.size(), 4u);
  expectColor(polygon.color, 1, 1, 1, 0xCC / 255.f);
  const auto& line = std::get<OutlineOverlay>(s.overlays[1].content);
  EXPECT_EQ(line.shape, OutlineShape::kPolyline);
  EXPECT_EQ(line.gap_px, 6);  // defaults to dash_px
  EXPECT_EQ(s.overlays[2].anchor, "tray");
  EXPECT_EQ(std::get<AllOutOfViewTrigger>(s.advance.at(0)).hold_s, 2);
  EXPECT_EQ(l().stepIndex("finish"), 3);
  EXPECT_EQ(l().stepIndex("nope"), -1);
}

TEST_F(ExampleLesson, MediaFilesOnceEach) {
  ASSERT_NE(lesson_, nullptr);
  const auto files = l().mediaFiles();
  ASSERT_EQ(files.size(), 4u);  // reference, clip, image, model
  for (const auto& f : files) EXPECT_TRUE(std::filesystem::exists(f)) << f;
}

TEST(LessonModel, DefaultsWhenLeftOut) {
  const auto dir = test::writeEmptyExampleMedia("LessonModel.Defaults");
  const test::FakeProbe probe;
  const LessonLoadResult r = parseLesson(R"({"lapar_lesson": 1, "title": "T",
      "reference_image": "reference.png",
      "steps": [{"id": "s", "title": "S", "overlays": [
        {"type": "video", "src": "clips/demo.mp4", "rect": [0, 0, 10, 10]},
        {"type": "outline", "shape": "polyline", "points": [[0, 0], [5, 5]]},
        {"type": "hud"}]}]})",
                                         dir, probe);
  ASSERT_TRUE(r.ok()) << problemsText(r);
  const Lesson& l = *r.lesson;
  EXPECT_FALSE(l.level.has_value());
  EXPECT_TRUE(l.instruments.empty());
  EXPECT_EQ(l.dominant_hand, Hand::kRight);
  const LessonStep& s = l.steps[0];
  ASSERT_EQ(s.advance.size(), 1u);
  EXPECT_EQ(std::get<KeyTrigger>(s.advance[0]).key, "space");
  const auto& v = std::get<VideoOverlay>(s.overlays[0].content);
  EXPECT_TRUE(v.loop);
  EXPECT_EQ(v.rate, 1);
  EXPECT_EQ(v.start_s, 0);
  EXPECT_EQ(s.overlays[0].opacity, 1);
  EXPECT_FALSE(s.overlays[0].show_until_s.has_value());
  const auto& o = std::get<OutlineOverlay>(s.overlays[1].content);
  EXPECT_EQ(o.width_px, 3);
  EXPECT_EQ(o.dash_px, 0);
  EXPECT_EQ(o.animation, Animation::kNone);
  expectColor(o.color, 1, 1, 1, 1);
  EXPECT_EQ(std::get<HudOverlay>(s.overlays[2].content).widgets.size(), 6u);  // all of them
}

TEST(LessonModel, ScreenFixedPointsScaleByPixelEdges) {
  // The reference frame's edges land on the frame's edges.
  EXPECT_EQ(screenToFrame({-0.5, -0.5}, {640, 360}, {1280, 720}), cv::Point2d(-0.5, -0.5));
  EXPECT_EQ(screenToFrame({639.5, 359.5}, {640, 360}, {1920, 1080}), cv::Point2d(1919.5, 1079.5));
  EXPECT_EQ(screenToFrame({0, 0}, {640, 360}, {1280, 720}), cv::Point2d(0.5, 0.5));
}

TEST(LessonModel, EnumNamesAreTheFilesNames) {
  EXPECT_EQ(toString(LessonLevel::kAdvanced), "advanced");
  EXPECT_EQ(toString(Animation::kMarchingDashes), "marching_dashes");
  EXPECT_EQ(toString(HudWidget::kOutOfView), "out_of_view");
  EXPECT_EQ(toString(HudCorner::kBottomRight), "bottom_right");
  EXPECT_EQ(typeName(OverlayContent(Model3dOverlay{})), "model_3d");
  EXPECT_EQ(typeName(Trigger(AllOutOfViewTrigger{})), "all_out_of_view");
  EXPECT_EQ(lessonKeyNames().size(), 26u + 10u + 12u + 12u);
}

TEST(LessonModel, ReadLessonThrowsEveryProblemAtOnce) {
  const auto dir = test::scratchDir("LessonModel.ReadLessonThrows");
  test::writeText(dir / "lesson.json", R"({"lapar_lesson": 1, "steps": []})");
  try {
    readLesson(dir);
    FAIL() << "no LessonError";
  } catch (const LessonError& e) {
    ASSERT_EQ(e.problems().size(), 3u);  // title, reference_image, steps
    const std::string what = e.what();
    EXPECT_NE(what.find("the lesson has 3 problems:"), std::string::npos) << what;
    EXPECT_NE(what.find("\n  lesson.json:/: a lesson needs \"title\""), std::string::npos) << what;
    EXPECT_NE(what.find("\n  lesson.json:/steps: needs at least one step"), std::string::npos);
  }
}

}  // namespace
}  // namespace lapar
