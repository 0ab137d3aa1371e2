// Every class of mistake in lesson.json is reported with its JSON Pointer and what was expected,
// and all of a file's mistakes come out of one load. Media are empty files here and a fake probe
// accepts them (lesson_media_test.cpp decodes real ones).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "lesson/format/lesson_loader.h"
#include "tests/lesson/lesson_fixture.h"

namespace lapar {
namespace {

using ::testing::ElementsAre;
using ::testing::IsEmpty;
using Json = nlohmann::json;

class LessonProblems : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = test::writeEmptyExampleMedia(std::string("LessonProblems.") + info->name());
  }
  std::vector<std::string> problemsOfText(const std::string& text) const {
    std::vector<std::string> out;
    for (const auto& p : parseLesson(text, dir_, probe_).problems) out.push_back(p.toString());
    return out;
  }
  std::vector<std::string> problems(const Json& lesson) const {
    return problemsOfText(lesson.dump());
  }
  // A one-step lesson with `overlay` in its step.
  static Json withOverlay(const Json& overlay) {
    Json l = test::exampleJson();
    l["steps"][0]["overlays"] = Json::array({overlay});
    return l;
  }
  static Json withTrigger(const Json& trigger) {
    Json l = test::exampleJson();
    l["steps"][0]["advance"] = trigger;
    return l;
  }

  std::filesystem::path dir_;
  test::FakeProbe probe_;
  Json l_ = test::exampleJson();
};

TEST_F(LessonProblems, TheExampleHasNone) { EXPECT_THAT(problems(l_), IsEmpty()); }

TEST_F(LessonProblems, MalformedJsonSaysLineAndColumn) {
  EXPECT_THAT(problemsOfText("{\n  \"lapar_lesson\": 1,\n  \"steps\": [1, 2\n}\n"),
              ElementsAre("lesson.json:/: not valid JSON: line 4, column 1: syntax error while "
                          "parsing array - unexpected '}'; expected ']'"));
  EXPECT_THAT(problemsOfText(""),
              ElementsAre("lesson.json:/: not valid JSON: line 1, column 1: syntax "
                          "error while parsing value - unexpected end of input; "
                          "expected '[', '{', or a literal"));
  EXPECT_THAT(problemsOfText("[1]"),
              ElementsAre("lesson.json:/: must be a lesson (an object), not an "
                          "array"));
}

TEST_F(LessonProblems, Version) {
  l_["lapar_lesson"] = 2;
  l_["from_the_future"] = true;  // not reported: version 2 may have it
  EXPECT_THAT(problems(l_), ElementsAre("lesson.json:/lapar_lesson: unsupported version 2: this "
                                        "lapar reads version 1"));
  l_["lapar_lesson"] = "1";
  EXPECT_THAT(problems(l_), ElementsAre("lesson.json:/lapar_lesson: must be the format's "
                                        "version, the integer 1, not \"1\""));
  // Without a version the rest is still checked, as version 1.
  l_.erase("lapar_lesson");
  EXPECT_THAT(problems(l_),
              ElementsAre("lesson.json:/: needs \"lapar_lesson\": 1 (the format's version)",
                          "lesson.json:/from_the_future: unknown key \"from_the_future\" in a "
                          "lesson; expected $schema, lapar_lesson, title, description, level, "
                          "reference_image, anchors, targets, instruments, dominant_hand, "
                          "reference_bands, overlays or steps"));
}

TEST_F(LessonProblems, UnknownKeysWithDidYouMean) {
  l_["titel"] = "x";
  l_["steps"][0]["instruction"] = "x";
  l_["steps"][0]["overlays"][1]["colour"] = "#FFFFFF";
  l_["instruments"][0]["detector"]["hue"] = 3;
  EXPECT_THAT(problems(l_),
              ElementsAre("lesson.json:/titel: unknown key \"titel\" in a lesson; did you mean "
                          "\"title\"?",
                          "lesson.json:/instruments/0/detector/hue: unknown key \"hue\" in a "
                          "marker detector; expected type, hue_deg, saturation, min_value, "
                          "min_area_px, tip_offset_widths or width_mm",
                          "lesson.json:/steps/0/instruction: unknown key \"instruction\" in a "
                          "step; did you mean \"instructions\"?",
                          "lesson.json:/steps/0/overlays/1/colour: unknown key \"colour\" in a "
                          "text overlay; did you mean \"color\"?"));
}

TEST_F(LessonProblems, KeysAreJsonPointerEscaped) {
  l_["a/b~c"] = 1;
  EXPECT_THAT(problems(l_)[0], ::testing::StartsWith("lesson.json:/a~1b~0c: unknown key"));
}

TEST_F(LessonProblems, WrongTypes) {
  l_["title"] = 3;
  l_["description"] = Json::array();
  l_["steps"][0]["overlays"][0]["loop"] = "yes";
  l_["steps"][0]["overlays"][0]["rect"] = {0, "0", 10, 10};
  l_["steps"][1]["overlays"] = "none";
  l_["steps"][2]["advance"] = "key";
  EXPECT_THAT(problems(l_),
              ElementsAre("lesson.json:/title: must be a string, not a number",
                          "lesson.json:/description: must be a string, not an array",
                          "lesson.json:/steps/0/overlays/0/rect/1: must be a number, not a string",
                          "lesson.json:/steps/0/overlays/0/loop: must be true or false, not a "
                          "string",
                          "lesson.json:/steps/1/overlays: must be a list, not a string",
                          "lesson.json:/steps/2/advance: must be a trigger (an object) or a list "
                          "of triggers, not a string"));
}

TEST_F(LessonProblems, MissingRequiredKeys) {
  EXPECT_THAT(problems(Json{{"lapar_lesson", 1}}),
              ElementsAre("lesson.json:/: a lesson needs \"title\"",
                          "lesson.json:/: a lesson needs \"reference_image\"",
                          "lesson.json:/: a lesson needs \"steps\""));
  l_["steps"][0].erase("title");
  l_["steps"][0]["overlays"][0].erase("src");
  l_["steps"][0]["overlays"][1].erase("at");
  l_["steps"][1]["overlays"][0].erase("type");
  EXPECT_THAT(problems(l_),
              ElementsAre("lesson.json:/steps/0: a step needs \"title\"",
                          "lesson.json:/steps/0/overlays/0: a video overlay needs \"src\"",
                          "lesson.json:/steps/0/overlays/1: a text overlay needs \"at\"",
                          "lesson.json:/steps/1/overlays/0: an overlay needs \"type\": one of "
                          "video, image, outline, text, hud, tip_trail, target or model_3d"));
}

TEST_F(LessonProblems, UnknownTypesAndValues) {
  l_["level"] = "expert";
  l_["steps"][0]["overlays"][0]["type"] = "vidoe";
  l_["steps"][0]["overlays"][1]["align"] = "centre";
  l_["steps"][0]["advance"] = {{"type", "tip_in"}};
  EXPECT_THAT(problems(l_),
              ElementsAre("lesson.json:/level: unknown value \"expert\"; expected beginner, "
                          "intermediate or advanced",
                          "lesson.json:/steps/0/overlays/0/type: unknown value \"vidoe\"; did you "
                          "mean \"video\"?",
                          "lesson.json:/steps/0/overlays/1/align: unknown value \"centre\"; did "
                          "you mean \"center\"?",
                          "lesson.json:/steps/0/advance/type: unknown value \"tip_in\"; expected "
                          "key, time, tip_in_target, metric or all_out_of_view"));
}

TEST_F(LessonProblems, UndefinedReferences) {
  l_["targets"][0]["anchor"] = "plat";
  l_["steps"][0]["overlays"][1]["anchor"] = "board";
  l_["overlays"][1]["tool"] = "rihgt";
  l_["steps"][1]["overlays"][0]["target"] = "start";
  l_["steps"][1]["advance"]["target"] = "nowhere";
  EXPECT_THAT(problems(l_),
              ElementsAre("lesson.json:/targets/0/anchor: anchor \"plat\" is not defined; did "
                          "you mean \"plate\"?",
                          "lesson.json:/overlays/1/tool: instrument \"rihgt\" is not defined; did "
                          "you mean \"right\"?",
                          "lesson.json:/steps/0/overlays/1/anchor: anchor \"board\" is not "
                          "defined; expected plate or tray",
                          "lesson.json:/steps/1/overlays/0/target: target \"start\" is not "
                          "defined; expected start_mark or tray_zone",
                          "lesson.json:/steps/1/advance/target: target \"nowhere\" is not "
                          "defined; expected start_mark or tray_zone"));
  Json bare = l_;
  bare.erase("anchors");
  bare.erase("targets");
  bare.erase("instruments");
  bare.erase("overlays");
  bare.erase("reference_bands");
  bare["steps"] = {
      {{"id", "s"},
       {"title", "S"},
       {"overlays", {{{"type", "text"}, {"text", "t"}, {"at", {0, 0}}, {"anchor", "plate"}}}},
       {"advance", {{"type", "all_out_of_view"}}}}};
  EXPECT_THAT(problems(bare),
              ElementsAre("lesson.json:/steps/0/overlays/0/anchor: anchor \"plate\" is not "
                          "defined; the lesson defines no anchors",
                          "lesson.json:/steps/0/advance/type: an all_out_of_view trigger needs "
                          "tracked instruments, and the lesson has no \"instruments\""));
}

TEST_F(LessonProblems, DuplicateIds) {
  l_["anchors"][1]["id"] = "plate";
  l_["targets"][1]["id"] = "start_mark";
  l_["instruments"][1]["id"] = "left";
  l_["steps"][3]["id"] = "watch";
  l_["steps"][2]["overlays"][0]["id"] = "demo";
  l_["overlays"][1]["id"] = "hud";
  const auto p = problems(l_);
  EXPECT_THAT(p, ::testing::IsSupersetOf(
                     {"lesson.json:/anchors/1/id: anchor id \"plate\" is used twice (first at "
                      "/anchors/0/id)",
                      "lesson.json:/targets/1/id: target id \"start_mark\" is used twice (first "
                      "at /targets/0/id)",
                      "lesson.json:/instruments/1/id: instrument id \"left\" is used twice "
                      "(first at /instruments/0/id)",
                      "lesson.json:/overlays/1/id: overlay id \"hud\" is used twice (first at "
                      "/overlays/0/id)",
                      "lesson.json:/steps/2/overlays/0/id: overlay id \"demo\" is used twice "
                      "(first at /steps/0/overlays/0/id)",
                      "lesson.json:/steps/3/id: step id \"watch\" is used twice (first at "
                      "/steps/0/id)"}));
}

TEST_F(LessonProblems, IdsAreShortNames) {
  l_["steps"][0]["id"] = "watch it";
  EXPECT_THAT(problems(l_), ElementsAre("lesson.json:/steps/0/id: must be a short name (at most "
                                        "64 letters, digits, '_' or '-'), not \"watch it\""));
}

TEST_F(LessonProblems, AnchorsUseTheAnchorsJsonMessages) {
  l_["anchors"][0] = {{"id", "plate"}, {"polygon", {{0, 0}, {1, 1}}}, {"radus", 3}};
  l_["anchors"][1]["model"] = "affine";
  EXPECT_THAT(problems(l_),
              ElementsAre("lesson.json:/anchors/0/radus: unknown key; expected id, point, "
                          "radius, rect, polygon or model",
                          "lesson.json:/anchors/0/polygon: needs at least 3 points",
                          "lesson.json:/anchors/1/model: unknown model \"affine\": expected "
                          "homography, similarity or translation"));
}

TEST_F(LessonProblems, RegionsOutsideTheReferenceFrame) {
  l_["anchors"][1]["point"] = {700, 100};
  l_["targets"][0]["point"] = {320, 400};
  EXPECT_THAT(problems(l_),
              ElementsAre("lesson.json:/anchors/1: anchor 'tray' lies outside the 640x360 "
                          "reference frame",
                          "lesson.json:/targets/0: target 'start_mark' lies outside the 640x360 "
                          "reference frame"));
}

TEST_F(LessonProblems, OutOfRangeNumbers) {
  Json& o = l_["steps"][0]["overlays"];
  o[0]["rate"] = 0;
  o[0]["start_s"] = -1;
  o[0]["opacity"] = 1.5;
  o[1]["size_px"] = -3;
  o[1]["show_from_s"] = 4;
  o[1]["show_until_s"] = 2;
  l_["steps"][1]["advance"]["hold_s"] = -0.5;
  l_["steps"][1]["overlays"][1]["width_px"] = -2;
  l_["steps"][2]["overlays"][0]["radius_px"] = 0;
  l_["overlays"][1]["length_s"] = 0;
  EXPECT_THAT(problems(l_),
              ElementsAre("lesson.json:/overlays/1/length_s: must be a number > 0, not 0",
                          "lesson.json:/steps/0/overlays/0/opacity: must be a number from 0 to 1, "
                          "not 1.5",
                          "lesson.json:/steps/0/overlays/0/rate: must be a number > 0, not 0",
                          "lesson.json:/steps/0/overlays/0/start_s: must be a number >= 0, not -1",
                          "lesson.json:/steps/0/overlays/1/show_until_s: must be after "
                          "show_from_s (4 s)",
                          "lesson.json:/steps/0/overlays/1/size_px: must be a number > 0, not -3",
                          "lesson.json:/steps/1/overlays/1/width_px: must be a number > 0, not -2",
                          "lesson.json:/steps/1/advance/hold_s: must be a number >= 0, not -0.5",
                          "lesson.json:/steps/2/overlays/0/radius_px: must be a number > 0, not "
                          "0"));
}

TEST_F(LessonProblems, Colours) {
  for (const char* bad : {"#GG0000", "#FFF", "FFFFFF", "#FFFFFFF", "#FFFFFF0"}) {
    l_["overlays"][1]["color"] = bad;
    EXPECT_THAT(problems(l_), ElementsAre("lesson.json:/overlays/1/color: must be a colour "
                                          "\"#RRGGBB\" or \"#RRGGBBAA\", not \"" +
                                          std::string(bad) + "\""));
  }
  l_["overlays"][1]["color"] = 255;
  EXPECT_THAT(problems(l_), ElementsAre("lesson.json:/overlays/1/color: must be a colour "
                                        "\"#RRGGBB\" or \"#RRGGBBAA\", not a number"));
  l_["overlays"][1]["color"] = "#a0B1c2";
  EXPECT_THAT(problems(l_), IsEmpty());
}

TEST_F(LessonProblems, OutlineGeometry) {
  EXPECT_THAT(problems(withOverlay({{"type", "outline"},
                                    {"shape", "polygon"},
                                    {"points", {{0, 0}, {10, 0}}},
                                    {"radius_px", 3}})),
              ElementsAre("lesson.json:/steps/0/overlays/0/radius_px: goes with circle outlines, "
                          "not polygon",
                          "lesson.json:/steps/0/overlays/0/points: needs at least 3 points, not "
                          "2"));
  EXPECT_THAT(
      problems(withOverlay({{"type", "outline"}, {"shape", "polyline"}, {"points", {{0, 0}}}})),
      ElementsAre("lesson.json:/steps/0/overlays/0/points: needs at least 2 points, not "
                  "1"));
  EXPECT_THAT(problems(withOverlay({{"type", "outline"}, {"shape", "circle"}})),
              ElementsAre("lesson.json:/steps/0/overlays/0: an outline overlay needs \"center\"",
                          "lesson.json:/steps/0/overlays/0: an outline overlay needs "
                          "\"radius_px\""));
  EXPECT_THAT(problems(withOverlay({{"type", "outline"},
                                    {"shape", "arrow"},
                                    {"from", {1, 2}},
                                    {"to", {1, 2}},
                                    {"head_px", 0}})),
              ElementsAre("lesson.json:/steps/0/overlays/0/to: must differ from \"from\"",
                          "lesson.json:/steps/0/overlays/0/head_px: must be a number > 0, not 0"));
  EXPECT_THAT(problems(withOverlay({{"type", "outline"},
                                    {"shape", "circle"},
                                    {"center", {1, 2}},
                                    {"radius_px", 5},
                                    {"animation", "marching_dashes"}})),
              ElementsAre("lesson.json:/steps/0/overlays/0/animation: \"marching_dashes\" needs a "
                          "dashed line (\"dash_px\" and \"gap_px\" > 0)"));
}

TEST_F(LessonProblems, Placements) {
  const Json image = {{"type", "image"}, {"src", "images/scissors.png"}};
  EXPECT_THAT(problems(withOverlay(image)),
              ElementsAre("lesson.json:/steps/0/overlays/0: needs a placement: \"rect\": [x, y, "
                          "width, height] or \"corners\": [top-left, top-right, bottom-right, "
                          "bottom-left]"));
  Json both = image;
  both["rect"] = {0, 0, 10, 10};
  both["corners"] = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  EXPECT_THAT(problems(withOverlay(both)),
              ElementsAre("lesson.json:/steps/0/overlays/0: has both \"rect\" and \"corners\"; "
                          "give one placement"));
  Json crossed = image;
  crossed["corners"] = {{0, 0}, {10, 0}, {0, 10}, {10, 10}};  // a bow tie
  const std::string quad =
      "lesson.json:/steps/0/overlays/0/corners: must be 4 points [top-left, "
      "top-right, bottom-right, bottom-left] making a convex quadrilateral, "
      "clockwise on the screen";
  EXPECT_THAT(problems(withOverlay(crossed)), ElementsAre(quad));
  crossed["corners"] = {{0, 0}, {0, 10}, {10, 10}, {10, 0}};  // mirrored
  EXPECT_THAT(problems(withOverlay(crossed)), ElementsAre(quad));
  crossed["corners"] = {{0, 0}, {10, 0}, {10, 10}};
  EXPECT_THAT(problems(withOverlay(crossed)), ElementsAre(quad));
  Json flat = image;
  flat["rect"] = {0, 0, 0, 10};
  EXPECT_THAT(problems(withOverlay(flat)),
              ElementsAre("lesson.json:/steps/0/overlays/0/rect/2: must be a number > 0, not 0"));
}

TEST_F(LessonProblems, HudWidgetsAndTools) {
  EXPECT_THAT(problems(withOverlay({{"type", "hud"},
                                    {"widgets", {"clock", "speeed", "clock", 3}},
                                    {"tools", {"left", "left", "middle"}},
                                    {"corner", "top_left"},
                                    {"at", {1, 2}}})),
              ElementsAre("lesson.json:/steps/0/overlays/0/widgets/1: unknown HUD widget "
                          "\"speeed\"; did you mean \"speed\"?",
                          "lesson.json:/steps/0/overlays/0/widgets/2: widget \"clock\" is listed "
                          "twice",
                          "lesson.json:/steps/0/overlays/0/widgets/3: unknown HUD widget 3; "
                          "expected clock, path, speed, idle, smoothness or out_of_view",
                          "lesson.json:/steps/0/overlays/0/tools/1: instrument \"left\" is listed "
                          "twice",
                          "lesson.json:/steps/0/overlays/0/tools/2: instrument \"middle\" is not "
                          "defined; expected left or right",
                          "lesson.json:/steps/0/overlays/0/at: give \"corner\" or \"at\", not "
                          "both"));
}

TEST_F(LessonProblems, AnAnchoredHudSitsAtItsAnchor) {
  const LessonLoadResult r =
      parseLesson(withOverlay({{"type", "hud"}, {"anchor", "tray"}}).dump(), dir_, probe_);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(std::get<HudOverlay>(r.lesson->steps[0].overlays[0].content).at, cv::Point2d(560, 300));
}

TEST_F(LessonProblems, AnchorsWhereTheyCannotApply) {
  EXPECT_THAT(problems(withOverlay({{"type", "tip_trail"}, {"tool", "left"}, {"anchor", "plate"}})),
              ElementsAre("lesson.json:/steps/0/overlays/0/anchor: a tip trail is drawn where "
                          "the tip was, on no anchor"));
  EXPECT_THAT(problems(withOverlay({{"type", "target"},
                                    {"target", "start_mark"},
                                    {"anchor", "plate"},
                                    {"animation", "marching_dashes"}})),
              ElementsAre("lesson.json:/steps/0/overlays/0/anchor: a target overlay follows its "
                          "target's anchor; set \"anchor\" on the target",
                          "lesson.json:/steps/0/overlays/0/animation: a target overlay animates "
                          "with \"none\" or \"pulse\""));
}

TEST_F(LessonProblems, Models3d) {
  EXPECT_THAT(problems(withOverlay({{"type", "model_3d"},
                                    {"src", "models/scissors.obj"},
                                    {"at", {1, 2}},
                                    {"rotation_deg", {0, 0}},
                                    {"scale", 0}})),
              ElementsAre("lesson.json:/steps/0/overlays/0/src: \"models/scissors.obj\" is not a "
                          "glTF model: expected a .gltf or .glb file",
                          "lesson.json:/steps/0/overlays/0/scale: must be a number > 0, not 0",
                          "lesson.json:/steps/0/overlays/0/rotation_deg: must be [x, y, z] (three "
                          "numbers of degrees)"));
  EXPECT_THAT(
      problems(withOverlay({{"type", "model_3d"}, {"src", "models/scissors.GLB"}, {"at", {1, 2}}})),
      ElementsAre("lesson.json:/steps/0/overlays/0/src: file \"models/scissors.GLB\" "
                  "does not exist"));
}

TEST_F(LessonProblems, Models3dOnATool) {
  // The fixture's lesson has instruments "left" and "right".
  EXPECT_THAT(problems(withOverlay({{"type", "model_3d"},
                                    {"src", "models/scissors.glb"},
                                    {"tool", "rihgt"},
                                    {"anchor", "plate"},
                                    {"at", {1, 2}},
                                    {"elevation_deg", 95},
                                    {"depth_mm", 0}})),
              ElementsAre("lesson.json:/steps/0/overlays/0/tool: instrument \"rihgt\" is not "
                          "defined; did you mean \"right\"?",
                          "lesson.json:/steps/0/overlays/0/anchor: a model on a tool follows its "
                          "tip, on no anchor: give \"tool\" or \"anchor\", not both",
                          "lesson.json:/steps/0/overlays/0/at: a model on a tool is drawn at its "
                          "tip; \"at\" places a model on an anchor's plane",
                          "lesson.json:/steps/0/overlays/0/depth_mm: must be a number > 0, not 0",
                          "lesson.json:/steps/0/overlays/0/elevation_deg: must be 0..90 (degrees "
                          "out of the picture towards the camera), not 95"));
  EXPECT_THAT(problems(withOverlay({{"type", "model_3d"},
                                    {"src", "models/scissors.glb"},
                                    {"at", {1, 2}},
                                    {"shaft_from", {0, 0}}})),
              ElementsAre("lesson.json:/steps/0/overlays/0/shaft_from: is for a model on a tool "
                          "(\"tool\"), not on an anchor's plane"));
  EXPECT_THAT(problems(withOverlay({{"type", "model_3d"},
                                    {"src", "models/scissors.glb"},
                                    {"tool", "right"},
                                    {"shaft_from", {1279, 0}},
                                    {"depth_mm", 90},
                                    {"elevation_deg", 40}})),
              IsEmpty());
}

TEST_F(LessonProblems, Instruments) {
  l_["instruments"][0]["id"] = "average";
  l_["instruments"][1]["hand"] = "left";
  l_["instruments"][1]["detector"] = {
      {"type", "marker"}, {"hue_deg", {400, 10}}, {"saturation", {1, 0}}};
  l_["dominant_hand"] = "right";
  const auto p = problems(l_);
  EXPECT_THAT(p, ::testing::IsSupersetOf(
                     {"lesson.json:/instruments/0/id: \"average\" is a reserved word (metric "
                      "triggers use it); choose another id",
                      "lesson.json:/instruments/1/detector/hue_deg: must be [low, high] with "
                      "both from 0 to 360, not [400,10]",
                      "lesson.json:/instruments/1/detector/saturation: must be [low, high] with "
                      "both from 0 to 1 and low <= high, not [1,0]",
                      "lesson.json:/dominant_hand: no instrument is in the right hand"}));
  // The hue may wrap through red (low > high); one instrument per hand.
  l_ = test::exampleJson();
  l_["instruments"][0]["detector"]["hue_deg"] = {340, 20};
  l_["instruments"][1]["hand"] = "left";
  EXPECT_THAT(problems(l_), ::testing::Contains("lesson.json:/instruments/1/hand: hand \"left\" "
                                                "already has an instrument (/instruments/0)"));
  l_ = test::exampleJson();
  l_["instruments"][0]["detector"] = {{"type", "cascade"}};
  EXPECT_THAT(problems(l_), ElementsAre("lesson.json:/instruments/0/detector/type: unknown value "
                                        "\"cascade\"; expected marker, shaft or model"));
}

TEST_F(LessonProblems, KeyAndTimeTriggers) {
  EXPECT_THAT(problems(withTrigger({{"type", "key"}, {"key", "spcae"}})),
              ElementsAre("lesson.json:/steps/0/advance/key: unknown key name \"spcae\"; did you "
                          "mean \"space\"?"));
  EXPECT_THAT(problems(withTrigger({{"type", "key"}, {"key", "ctrl+q"}})),
              ElementsAre("lesson.json:/steps/0/advance/key: unknown key name \"ctrl+q\"; "
                          "expected a..z, 0..9, space, enter, tab, backspace, left, right, up, "
                          "down, page_up, page_down, home, end or f1..f12"));
  EXPECT_THAT(problems(withTrigger(Json::array(
                  {{{"type", "time"}, {"after_s", 0}}, {{"type", "time"}, {"key", "n"}}}))),
              ElementsAre("lesson.json:/steps/0/advance/0/after_s: must be a number > 0, not 0",
                          "lesson.json:/steps/0/advance/1/key: unknown key \"key\" in a time "
                          "trigger; expected type or after_s",
                          "lesson.json:/steps/0/advance/1: a time trigger needs \"after_s\""));
  EXPECT_THAT(problems(withTrigger(Json::array())),
              ElementsAre("lesson.json:/steps/0/advance: needs at least one trigger (or leave it "
                          "out: space)"));
}

TEST_F(LessonProblems, MetricTriggers) {
  EXPECT_THAT(problems(withTrigger({{"type", "metric"},
                                    {"metric", "path_lenght"},
                                    {"at_least", 1},
                                    {"at_most", 2},
                                    {"scope", "lesson"}})),
              ElementsAre("lesson.json:/steps/0/advance/metric: unknown metric \"path_lenght\"; "
                          "did you mean \"path_length\"?",
                          "lesson.json:/steps/0/advance/scope: unknown value \"lesson\"; "
                          "expected step or task",
                          "lesson.json:/steps/0/advance: a metric trigger needs exactly one of "
                          "\"at_least\" and \"at_most\""));
  EXPECT_THAT(problems(withTrigger({{"type", "metric"},
                                    {"metric", "bimanual_dexterity"},
                                    {"tool", "left"},
                                    {"at_least", 0.5}})),
              ElementsAre("lesson.json:/steps/0/advance/tool: bimanual_dexterity is of both "
                          "hands: leave out \"tool\""));
  EXPECT_THAT(
      problems(withTrigger(
          {{"type", "metric"}, {"metric", "idle_time_pct"}, {"tool", "third"}, {"at_most", 10}})),
      ElementsAre("lesson.json:/steps/0/advance/tool: instrument \"third\" is not "
                  "defined; expected left or right"));
  l_["instruments"].erase(0);  // right only
  l_["steps"][0]["advance"] = {
      {"type", "metric"}, {"metric", "mean_speed"}, {"tool", "average"}, {"at_most", 10}};
  l_["steps"][1]["advance"] = {
      {"type", "metric"}, {"metric", "bimanual_dexterity"}, {"at_least", 0.5}};
  l_["overlays"][0].erase("tools");
  EXPECT_THAT(problems(l_),
              ElementsAre("lesson.json:/steps/0/advance/tool: \"average\" needs an instrument in "
                          "the left hand",
                          "lesson.json:/steps/1/advance/metric: bimanual_dexterity needs two "
                          "instruments"));
}

TEST_F(LessonProblems, TipTriggers) {
  EXPECT_THAT(problems(withTrigger({{"type", "tip_in_target"},
                                    {"target", "start_mark"},
                                    {"tool", "lefty"},
                                    {"hold_s", -1}})),
              ElementsAre("lesson.json:/steps/0/advance/tool: instrument \"lefty\" is not "
                          "defined; did you mean \"left\"?",
                          "lesson.json:/steps/0/advance/hold_s: must be a number >= 0, not -1"));
  const LessonLoadResult r = parseLesson(
      withTrigger({{"type", "tip_in_target"}, {"target", "tray_zone"}, {"tool", "any"}}).dump(),
      dir_, probe_);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(std::get<TipInTargetTrigger>(r.lesson->steps[0].advance[0]).tool, "");
}

TEST_F(LessonProblems, ReferenceBands) {
  l_["reference_bands"] = {{"metrics", {{"path_lenth", {{"good", {0, 1}}}}}}};
  EXPECT_THAT(problems(l_), ElementsAre("lesson.json:/reference_bands/metrics/path_lenth: "
                                        "unknown metric (use the keys of lapar metrics' JSON)"));
  l_["reference_bands"] = {{"steps", {{"cutting", {{"path_length", {{"good", {0, 1}}}}}}}}};
  EXPECT_THAT(problems(l_), ElementsAre("lesson.json:/reference_bands: bands for step "
                                        "\"cutting\", which the lesson does not have; expected "
                                        "watch, grasp, cut or finish"));
  test::writeText(dir_ / "bands.json", R"({"metrics": {"speed": {"good": [0, 1]}}})");
  l_["reference_bands"] = "bands.json";
  EXPECT_THAT(problems(l_), ElementsAre("bands.json:/metrics/speed: unknown metric (use the keys "
                                        "of lapar metrics' JSON)"));
  l_["reference_bands"] = 3;
  EXPECT_THAT(problems(l_), ElementsAre("lesson.json:/reference_bands: must be a bands file's "
                                        "name or a bands object, not a number"));
}

TEST_F(LessonProblems, EveryProblemAtOnceInDocumentOrder) {
  l_["titel"] = "Pattern cutting";
  l_["anchors"][1]["radius"] = -4;
  l_["steps"][0]["overlays"][0]["src"] = "clips/x.mp4";
  l_["steps"][0]["overlays"][1]["color"] = "white";
  l_["steps"][1]["overlays"][1]["anchor"] = "plat";
  l_["steps"][2]["overlays"][0]["shape"] = "ellipse";
  l_["steps"][2]["advance"]["metric"] = "speed";
  l_["steps"][3]["id"] = "cut";
  EXPECT_THAT(problems(l_),
              ElementsAre("lesson.json:/titel: unknown key \"titel\" in a lesson; did you mean "
                          "\"title\"?",
                          "lesson.json:/anchors/1/radius: must be a positive number of pixels",
                          "lesson.json:/steps/0/overlays/0/src: file \"clips/x.mp4\" does not "
                          "exist",
                          "lesson.json:/steps/0/overlays/1/color: must be a colour \"#RRGGBB\" or "
                          "\"#RRGGBBAA\", not \"white\"",
                          "lesson.json:/steps/1/overlays/1/anchor: anchor \"plat\" is not "
                          "defined; did you mean \"plate\"?",
                          "lesson.json:/steps/2/overlays/0/shape: unknown value \"ellipse\"; "
                          "expected polyline, polygon, circle or arrow",
                          "lesson.json:/steps/2/advance/metric: unknown metric \"speed\"; "
                          "expected time_s, path_length, depth, mean_speed, mean_acceleration, "
                          "mean_jerk, motion_smoothness, normalised_jerk, log_dimensionless_jerk, "
                          "idle_time_pct, economy_of_area, economy_of_volume, "
                          "number_of_movements, distance_efficiency, out_of_view_pct, "
                          "working_volume or bimanual_dexterity",
                          "lesson.json:/steps/3/id: step id \"cut\" is used twice (first at "
                          "/steps/2/id)"));
}

}  // namespace
}  // namespace lapar
