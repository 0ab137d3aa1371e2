// docs/ stays true to the parser: LESSONS.md shows the example lesson unchanged, and the JSON
// Schema accepts what the checker accepts and rejects what it rejects (for the mistakes a schema
// can see), using Python's jsonschema when it is installed.
#include <gtest/gtest.h>

#include <functional>

#include "lesson/format/lesson_loader.h"
#include "tests/lesson/lesson_fixture.h"

namespace lapar {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using Edit = std::function<void(Json&)>;

fs::path docs() { return test::sourceDir() / "docs"; }
// Debian's python3-jsonschema (./run installs it) lives with /usr/bin/python3, whatever PATH says.
std::string python() { return fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3"; }

// The first ```json block after `heading` in a Markdown file.
std::string jsonBlockAfter(const std::string& markdown, const std::string& heading) {
  const size_t at = markdown.find(heading);
  if (at == std::string::npos) return "";
  const size_t start = markdown.find("```json\n", at);
  if (start == std::string::npos) return "";
  const size_t end = markdown.find("\n```", start + 8);
  return markdown.substr(start + 8, end - start - 8);
}

TEST(LessonDocs, WorkedExampleIsTheTestedLesson) {
  const std::string block = jsonBlockAfter(test::readText(docs() / "LESSONS.md"),
                                           "## Worked example");
  ASSERT_FALSE(block.empty()) << "no ```json block after \"## Worked example\" in LESSONS.md";
  EXPECT_EQ(Json::parse(block), test::exampleJson())
      << "docs/LESSONS.md's example differs from tests/lesson/data/example/lesson.json";
}

TEST(LessonDocs, SchemaIsDraft2020) {
  const Json schema = Json::parse(test::readText(docs() / "lesson.schema.json"));
  EXPECT_EQ(schema.value("$schema", ""), "https://json-schema.org/draft/2020-12/schema");
  EXPECT_EQ(schema["properties"]["lapar_lesson"]["const"], kLessonFormatVersion);
}

// Lessons both must accept: the example, one with nothing optional, one with what it lacks.
std::vector<std::pair<std::string, Edit>> validLessons() {
  return {
      {"example", [](Json&) {}},
      {"minimal",
       [](Json& l) {
         l = {{"lapar_lesson", 1},
              {"title", "T"},
              {"reference_image", "reference.png"},
              {"steps", {{{"id", "s"}, {"title", "S"}}}}};
       }},
      {"the other keys",
       [](Json& l) {
         l["$schema"] = "../docs/lesson.schema.json";
         l["anchors"].push_back({{"id", "poly"}, {"polygon", {{10, 10}, {60, 10}, {30, 50}}}});
         l["targets"].push_back({{"id", "tri"}, {"polygon", {{10, 10}, {60, 10}, {30, 50}}}});
         l["instruments"][0]["detector"] = {{"type", "model"}, {"src", "models/tips.xml"}};
         l["instruments"][1].erase("detector");
         l["reference_bands"] = {{"units", "px"}, {"metrics", {{"bimanual_dexterity",
                                                                 {{"good", {0.5, nullptr}}}}}}};
         l["overlays"][0] = {{"type", "hud"}, {"anchor", "tray"}, {"at", {500, 200}},
                             {"out_of_view_after_s", 1}, {"show_from_s", 2},
                             {"show_until_s", 9}};
         Json& o = l["steps"][0]["overlays"];
         o[0].erase("rect");
         o[0]["corners"] = {{432, 8}, {632, 8}, {632, 120}, {432, 120}};
         o[0]["loop"] = false;
         o[0]["rate"] = 2;
         o[0]["start_s"] = 0.5;
         o[1]["align"] = "right";
         l["steps"][2]["overlays"].push_back({{"type", "model_3d"}, {"src", "models/scissors.glb"},
                                              {"tool", "right"}, {"depth_mm", 90},
                                              {"shaft_from", {639, 0}}, {"elevation_deg", 40}});
         l["steps"][0].erase("advance");
         l["steps"][1]["advance"] = Json::array(
             {{{"type", "tip_in_target"}, {"target", "tri"}, {"tool", "any"}},
              {{"type", "metric"}, {"metric", "mean_speed"}, {"tool", "average"},
               {"scope", "task"}, {"at_most", 30}},
              {{"type", "metric"}, {"metric", "bimanual_dexterity"}, {"at_least", 0.8}},
              {{"type", "key"}, {"key", "f12"}}});
       }},
  };
}

// One mistake each, of the kinds a schema can see.
std::vector<std::pair<std::string, Edit>> invalidLessons() {
  auto overlay = [](size_t step, size_t i, const std::string& key, Json value) -> Edit {
    return [=](Json& l) { l["steps"][step]["overlays"][i][key] = value; };
  };
  return {
      {"unknown top key", [](Json& l) { l["titel"] = "x"; }},
      {"unknown step key", [](Json& l) { l["steps"][0]["instruction"] = "x"; }},
      {"unknown overlay key", overlay(0, 1, "colour", "#FFFFFF")},
      {"key of another type", overlay(0, 1, "loop", true)},
      {"unknown trigger key", [](Json& l) { l["steps"][3]["advance"]["after_s"] = 1; }},
      {"unknown anchor key", [](Json& l) { l["anchors"][0]["radus"] = 3; }},
      {"unknown target key", [](Json& l) { l["targets"][0]["model"] = "homography"; }},
      {"unknown detector key", [](Json& l) { l["instruments"][0]["detector"]["hue"] = 3; }},
      {"version 2", [](Json& l) { l["lapar_lesson"] = 2; }},
      {"title a number", [](Json& l) { l["title"] = 3; }},
      {"no title", [](Json& l) { l.erase("title"); }},
      {"no steps", [](Json& l) { l["steps"] = Json::array(); }},
      {"step without title", [](Json& l) { l["steps"][0].erase("title"); }},
      {"id with a space", [](Json& l) { l["steps"][0]["id"] = "a b"; }},
      {"unknown level", [](Json& l) { l["level"] = "expert"; }},
      {"unknown overlay type", overlay(0, 0, "type", "vidoe")},
      {"unknown shape", overlay(2, 0, "shape", "ellipse")},
      {"radius_px on a polygon", overlay(3, 0, "radius_px", 3)},
      {"polygon of 2 points", overlay(3, 0, "points", Json{{0, 0}, {5, 5}})},
      {"circle without radius", [](Json& l) { l["steps"][2]["overlays"][0].erase("radius_px"); }},
      {"rate 0", overlay(0, 0, "rate", 0)},
      {"opacity 1.5", overlay(0, 0, "opacity", 1.5)},
      {"negative width", overlay(3, 0, "width_px", -1)},
      {"malformed colour", overlay(3, 0, "color", "#FFF")},
      {"empty text", overlay(0, 1, "text", "")},
      {"rect of width 0", overlay(0, 0, "rect", Json{0, 0, 0, 10})},
      {"rect and corners", overlay(0, 0, "corners", Json{{0, 0}, {9, 0}, {9, 9}, {0, 9}})},
      {"no placement", [](Json& l) { l["steps"][0]["overlays"][0].erase("rect"); }},
      {"absolute path", overlay(0, 0, "src", "/etc/passwd")},
      {"unknown widget", [](Json& l) { l["overlays"][0]["widgets"] = {"speeed"}; }},
      {"corner and at", [](Json& l) { l["overlays"][0]["at"] = {1, 2}; }},
      {"anchored trail", [](Json& l) { l["overlays"][1]["anchor"] = "plate"; }},
      {"anchored target overlay", overlay(1, 0, "anchor", "plate")},
      {"marching target", overlay(1, 0, "animation", "marching_dashes")},
      {"model not glTF", overlay(2, 2, "src", "models/scissors.obj")},
      {"rotation of 2", overlay(2, 2, "rotation_deg", Json{0, 0})},
      {"model on a tool and an anchor", overlay(2, 2, "tool", "right")},
      {"depth on a plane's model", overlay(2, 2, "depth_mm", 90)},
      {"tool model at 95 degrees",
       [](Json& l) {
         l["steps"][2]["overlays"][2] = {{"type", "model_3d"}, {"src", "models/scissors.glb"},
                                         {"tool", "right"}, {"elevation_deg", 95}};
       }},
      {"unknown key name", [](Json& l) { l["steps"][0]["advance"][0]["key"] = "spcae"; }},
      {"time 0", [](Json& l) { l["steps"][0]["advance"][1]["after_s"] = 0; }},
      {"empty advance", [](Json& l) { l["steps"][0]["advance"] = Json::array(); }},
      {"unknown metric", [](Json& l) { l["steps"][2]["advance"]["metric"] = "speed"; }},
      {"at_least and at_most", [](Json& l) { l["steps"][2]["advance"]["at_most"] = 5; }},
      {"negative hold", [](Json& l) { l["steps"][3]["advance"]["hold_s"] = -1; }},
      {"reserved instrument id", [](Json& l) { l["instruments"][0]["id"] = "average"; }},
      {"unknown hand", [](Json& l) { l["instruments"][0]["hand"] = "lft"; }},
      {"hue 400", [](Json& l) { l["instruments"][0]["detector"]["hue_deg"] = {0, 400}; }},
      {"bands with unknown metric",
       [](Json& l) { l["reference_bands"] = {{"metrics", {{"speed", {{"good", {0, 1}}}}}}}; }},
  };
}

class LessonSchema : public ::testing::Test {
 protected:
  void SetUp() override {
    if (test::runCommand({python(), "-c", "import jsonschema"}, 60).exit_code != 0)
      GTEST_SKIP() << "Python's jsonschema is not installed";
    // One folder per test: ctest runs this suite's tests concurrently.
    dir_ = test::writeEmptyExampleMedia(
        std::string("LessonSchema.") +
        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    test::writeText(dir_ / "models" / "tips.xml", "");
  }
  // Writes each lesson, asks the checker, and returns the schema's verdicts ("valid" / "invalid").
  std::vector<std::string> schemaVerdicts(const std::vector<std::pair<std::string, Edit>>& cases,
                                          bool expect_checker_ok) {
    std::vector<std::string> argv = {python(), "-c",
                                     "import json, sys, jsonschema\n"
                                     "v = jsonschema.Draft202012Validator(json.load(open("
                                     "sys.argv[1])))\n"
                                     "for f in sys.argv[2:]:\n"
                                     "    print('valid' if v.is_valid(json.load(open(f))) else "
                                     "'invalid')\n",
                                     (docs() / "lesson.schema.json").string()};
    for (size_t i = 0; i < cases.size(); ++i) {
      Json lesson = test::exampleJson();
      cases[i].second(lesson);
      const fs::path file = dir_ / ("case" + std::to_string(i) + ".json");
      test::writeText(file, lesson.dump());
      argv.push_back(file.string());
      const LessonLoadResult r = parseLesson(lesson.dump(), dir_, probe_);
      EXPECT_EQ(r.ok(), expect_checker_ok)
          << cases[i].first << ": " << (r.problems.empty() ? "" : r.problems[0].toString());
    }
    const test::CommandResult result = test::runCommand(argv, 120);
    EXPECT_EQ(result.exit_code, 0) << result.output;
    std::vector<std::string> verdicts;
    std::stringstream lines(result.output);
    for (std::string line; std::getline(lines, line);) verdicts.push_back(line);
    return verdicts;
  }

  fs::path dir_;
  test::FakeProbe probe_;
};

TEST_F(LessonSchema, AcceptsWhatTheCheckerAccepts) {
  const auto cases = validLessons();
  const auto verdicts = schemaVerdicts(cases, true);
  ASSERT_EQ(verdicts.size(), cases.size());
  for (size_t i = 0; i < cases.size(); ++i) EXPECT_EQ(verdicts[i], "valid") << cases[i].first;
}

TEST_F(LessonSchema, RejectsWhatTheCheckerRejects) {
  const auto cases = invalidLessons();
  const auto verdicts = schemaVerdicts(cases, false);
  ASSERT_EQ(verdicts.size(), cases.size());
  for (size_t i = 0; i < cases.size(); ++i) EXPECT_EQ(verdicts[i], "invalid") << cases[i].first;
}

}  // namespace
}  // namespace lapar
