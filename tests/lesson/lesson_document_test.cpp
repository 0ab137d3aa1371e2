// LessonDocument: undo / redo of edits and gestures, dirty state against the saved text,
// validation in lapar lesson check's words, and the editing helpers' geometry.
#include <gtest/gtest.h>

#include "lesson/format/lesson_document.h"
#include "tests/lesson/lesson_fixture.h"

namespace lapar {
namespace {

using test::readText;
using test::writeText;
namespace fs = std::filesystem;

LessonDocument exampleDocument(const std::string& name) {
  const auto dir = test::writeEmptyExampleMedia(name);
  writeText(dir / kLessonFileName, test::exampleJson().dump(2));
  static const test::FakeProbe probe;
  return LessonDocument::open(dir, probe);
}

TEST(LessonDocument, UndoAndRedoEdits) {
  LessonDocument doc = exampleDocument("LessonDocument.Undo");
  EXPECT_FALSE(doc.dirty());
  EXPECT_FALSE(doc.canUndo());
  doc.edit("Rename", [](Lesson& l) { l.title = "One"; });
  doc.edit("Rename again", [](Lesson& l) { l.title = "Two"; });
  EXPECT_TRUE(doc.dirty());
  EXPECT_EQ(doc.undoName(), "Rename again");
  doc.undo();
  EXPECT_EQ(doc.lesson().title, "One");
  EXPECT_EQ(doc.redoName(), "Rename again");
  doc.undo();
  EXPECT_EQ(doc.lesson().title, "Pattern cutting");
  EXPECT_FALSE(doc.dirty());  // back to the saved text
  doc.redo();
  EXPECT_EQ(doc.lesson().title, "One");
  doc.edit("Other", [](Lesson& l) { l.title = "Three"; });
  EXPECT_FALSE(doc.canRedo());  // a new edit drops what was undone
}

TEST(LessonDocument, AGestureIsOneUndoStep) {
  LessonDocument doc = exampleDocument("LessonDocument.Gesture");
  const cv::Point2d before = *overlayCentre(doc.lesson().steps[2].overlays[0]);
  doc.beginGesture("Drag");
  for (int i = 0; i < 10; ++i)
    doc.edit("Drag", [](Lesson& l) { translateOverlay(l.steps[2].overlays[0], {1, 2}); });
  doc.endGesture();
  EXPECT_EQ(*overlayCentre(doc.lesson().steps[2].overlays[0]), before + cv::Point2d(10, 20));
  doc.undo();
  EXPECT_EQ(*overlayCentre(doc.lesson().steps[2].overlays[0]), before);
  EXPECT_FALSE(doc.canUndo());
  // A gesture that changed nothing leaves no step.
  doc.beginGesture("Nothing");
  doc.endGesture();
  EXPECT_EQ(doc.undoName(), "");
}

TEST(LessonDocument, ProblemsAreThoseOfLessonCheck) {
  LessonDocument doc = exampleDocument("LessonDocument.Problems");
  EXPECT_TRUE(doc.problems().empty());
  doc.edit("Break", [](Lesson& l) {
    l.steps[1].overlays[1].anchor = "nowhere";
    l.steps[0].id = "grasp";  // twice
  });
  std::vector<std::string> lines;
  for (const auto& p : doc.problems()) lines.push_back(p.toString());
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], "lesson.json:/steps/1/id: step id \"grasp\" is used twice (first at "
                      "/steps/0/id)");
  EXPECT_EQ(lines[1], "lesson.json:/steps/1/overlays/1/anchor: anchor \"nowhere\" is not "
                      "defined; expected plate or tray");
  // The same words lapar lesson check prints: it reads the saved file the same way.
  doc.save();
  const test::FakeProbe probe;
  const auto r = loadLesson(doc.dir(), probe);
  ASSERT_EQ(r.problems.size(), 2u);
  EXPECT_EQ(r.problems[1].toString(), lines[1]);
  doc.undo();
  EXPECT_TRUE(doc.problems().empty());
}

TEST(LessonDocument, SaveKeepsTheBackupAndClearsDirty) {
  LessonDocument doc = exampleDocument("LessonDocument.Save");
  const std::string before = readText(doc.dir() / kLessonFileName);
  doc.edit("Rename", [](Lesson& l) { l.title = "Saved"; });
  doc.save();
  EXPECT_FALSE(doc.dirty());
  EXPECT_EQ(readText(doc.dir() / kLessonBackupName), before);
  EXPECT_EQ(readText(doc.dir() / kLessonFileName), doc.text());
  const test::FakeProbe probe;
  EXPECT_EQ(LessonDocument::open(doc.dir(), probe).lesson().title, "Saved");
}

TEST(LessonDocument, OpeningABrokenLessonListsItsProblems) {
  const auto dir = test::writeEmptyExampleMedia("LessonDocument.Broken");
  writeText(dir / kLessonFileName, R"({"lapar_lesson": 1, "titel": "x"})");
  const test::FakeProbe probe;
  const std::string error = test::errorOf([&] { LessonDocument::open(dir, probe); });
  EXPECT_NE(error.find("lesson.json:/titel: unknown key \"titel\""), std::string::npos) << error;
}

TEST(LessonDocument, ANewLessonIsValidOnceSaved) {
  const auto dir = test::scratchDir("LessonDocument.New");
  writeText(dir / "reference.png", "");
  const test::FakeProbe probe;
  LessonDocument doc = LessonDocument::create(dir, "reference.png", {640, 360}, probe);
  EXPECT_TRUE(doc.dirty());
  EXPECT_TRUE(doc.problems().empty()) << doc.problems()[0].toString();
  doc.save();
  EXPECT_EQ(LessonDocument::open(dir, probe).lesson().steps.at(0).id, "step1");
}

Overlay outline(OutlineShape shape, std::vector<cv::Point2d> points) {
  OutlineOverlay o;
  o.shape = shape;
  o.points = std::move(points);
  return Overlay{"o", "", "", 0, std::nullopt, 1, o};
}

TEST(LessonEditing, MovesScalesAndRotatesOverlays) {
  Overlay line = outline(OutlineShape::kPolyline, {{0, 0}, {10, 0}});
  translateOverlay(line, {5, 5});
  EXPECT_EQ(overlayPoints(line), (std::vector<cv::Point2d>{{5, 5}, {15, 5}}));
  scaleOverlay(line, {10, 5}, 2);
  EXPECT_EQ(overlayPoints(line), (std::vector<cv::Point2d>{{0, 5}, {20, 5}}));
  rotateOverlay(line, {10, 5}, 90);
  const auto p = overlayPoints(line);
  EXPECT_NEAR(p[0].x, 10, 1e-9);
  EXPECT_NEAR(p[0].y, -5, 1e-9);  // y down: +90 degrees turns clockwise on the screen

  OutlineOverlay circle;
  circle.shape = OutlineShape::kCircle;
  circle.center = {50, 50};
  circle.radius_px = 10;
  Overlay c{"c", "", "", 0, std::nullopt, 1, circle};
  scaleOverlay(c, {50, 50}, 3);
  EXPECT_EQ(std::get<OutlineOverlay>(c.content).radius_px, 30);
  moveOverlayPoint(c, 1, {50, 90});  // the rim handle
  EXPECT_EQ(std::get<OutlineOverlay>(c.content).radius_px, 40);
  EXPECT_EQ(*overlayCentre(c), cv::Point2d(50, 50));
}

TEST(LessonEditing, RectPicturesStayRectsUntilRotated) {
  ImageOverlay image;
  image.placement.rect = cv::Rect2d(10, 10, 20, 10);
  image.placement.corners = {cv::Point2d(9.5, 9.5), {29.5, 9.5}, {29.5, 19.5}, {9.5, 19.5}};
  Overlay o{"i", "", "", 0, std::nullopt, 1, image};
  translateOverlay(o, {1, 2});
  scaleOverlay(o, {10.5, 11.5}, 2);
  ASSERT_TRUE(std::get<ImageOverlay>(o.content).placement.rect);
  EXPECT_EQ(*std::get<ImageOverlay>(o.content).placement.rect, cv::Rect2d(11, 12, 40, 20));
  rotateOverlay(o, {20, 20}, 10);
  EXPECT_FALSE(std::get<ImageOverlay>(o.content).placement.rect);
}

TEST(LessonEditing, StepsAndAnchors) {
  Lesson l;
  insertStep(l, -1);
  insertStep(l, 0);
  insertStep(l, 0);
  ASSERT_EQ(l.steps.size(), 3u);
  EXPECT_EQ(l.steps[0].id, "step1");
  EXPECT_EQ(l.steps[1].id, "step3");
  moveStep(l, 0, 2);
  EXPECT_EQ(l.steps[2].id, "step1");
  removeStep(l, 1);
  EXPECT_EQ(l.steps.size(), 2u);
  removeStep(l, 0);
  removeStep(l, 0);  // the last step stays
  EXPECT_EQ(l.steps.size(), 1u);
  l.anchors.push_back({"a1", pointRegion({5, 5}, 3), MotionModel::kHomography});
  l.steps[0].overlays.push_back(outline(OutlineShape::kPolyline, {{0, 0}, {1, 1}}));
  l.steps[0].overlays[0].anchor = "a1";
  EXPECT_EQ(freshId(l, IdKind::kAnchor, "a"), "a2");
  EXPECT_EQ(freshId(l, IdKind::kOverlay, "o"), "o1");
  l.steps[0].overlays[0].id = "o1";
  EXPECT_EQ(freshId(l, IdKind::kOverlay, "o"), "o2");
  removeAnchor(l, "a1");
  EXPECT_TRUE(l.anchors.empty());
  EXPECT_EQ(l.steps[0].overlays[0].anchor, "");
}

// One instrument per hand, named after it; what names an instrument is listed so that its
// removal can be refused.
TEST(LessonEditing, InstrumentsAndWhatUsesThem) {
  Lesson l;
  l.steps.push_back({.id = "cut", .title = "Cut"});
  EXPECT_EQ(addInstrument(l, Hand::kLeft), "left");
  EXPECT_EQ(addInstrument(l, Hand::kRight), "right");
  ASSERT_EQ(l.instruments.size(), 2u);
  EXPECT_EQ(l.instruments[1].hand, Hand::kRight);
  l.instruments[0].id = "grasper";
  EXPECT_EQ(addInstrument(l, Hand::kLeft), "left");  // the name is free again
  l.instruments.pop_back();
  EXPECT_EQ(addInstrument(l, Hand::kRight), "right1");
  l.instruments.pop_back();

  EXPECT_TRUE(instrumentUsers(l, "grasper").empty());
  Overlay trail{.id = "trail"};
  trail.content = TipTrailOverlay{.tool = "grasper"};
  l.overlays.push_back(trail);
  Overlay hud{.id = "hud"};
  hud.content = HudOverlay{.tools = {"right", "grasper"}};
  l.steps[0].overlays.push_back(hud);
  l.steps[0].advance.push_back(TipInTargetTrigger{.target = "t", .tool = "grasper"});
  EXPECT_EQ(
      instrumentUsers(l, "grasper"),
      (std::vector<std::string>{"overlay \"trail\"", "overlay \"hud\"", "step \"cut\"'s trigger"}));
  EXPECT_EQ(instrumentUsers(l, "right"), (std::vector<std::string>{"overlay \"hud\""}));
  removeInstrument(l, "grasper");
  ASSERT_EQ(l.instruments.size(), 1u);
  EXPECT_EQ(l.instruments[0].id, "right");
}

TEST(LessonEditing, ImportCopiesFilesFromOutsideTheFolder) {
  const auto dir = test::scratchDir("LessonEditing.Import");
  writeText(dir / "lesson" / "images" / "in.png", "a");
  writeText(dir / "outside" / "pic.png", "b");
  EXPECT_EQ(importMedia(dir / "lesson", dir / "lesson" / "images" / "in.png", "images"),
            "images/in.png");
  EXPECT_EQ(importMedia(dir / "lesson", dir / "outside" / "pic.png", "images"), "images/pic.png");
  EXPECT_EQ(importMedia(dir / "lesson", dir / "outside" / "pic.png", "images"),
            "images/pic-2.png");
  EXPECT_EQ(readText(dir / "lesson" / "images" / "pic-2.png"), "b");
  const std::string error =
      test::errorOf([&] { importMedia(dir / "lesson", dir / "missing.png", "images"); });
  EXPECT_NE(error.find("missing.png"), std::string::npos) << error;
}

}  // namespace
}  // namespace lapar
