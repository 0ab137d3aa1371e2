// writeLessonJson: every part of the format survives parse(write(L)), the text is canonical
// (writing the reparsed lesson gives the same bytes), and what it writes says what the source
// file said, with only documented defaults left out.
#include <gtest/gtest.h>

#include <set>

#include "lesson/format/lesson_writer.h"
#include "tests/lesson/lesson_fixture.h"

namespace lapar {
namespace {

using test::readText;
using test::writeText;

using Json = nlohmann::json;

std::string problemsText(const LessonLoadResult& r) {
  std::string text;
  for (const auto& p : r.problems) text += p.toString() + "\n";
  return text;
}

// Every file as a picture of `size` (the tutorials' reference is 1280x720) or a 4 s video.
class SizedProbe final : public MediaProbe {
 public:
  explicit SizedProbe(cv::Size size) : size_(size) {}
  MediaInfo probe(const std::filesystem::path&, MediaKind kind) const override {
    return {size_, kind == MediaKind::kVideo ? 4'000'000 : -1};
  }

 private:
  cv::Size size_;
};

Lesson parsed(const std::string& text, const std::filesystem::path& dir, const MediaProbe& probe) {
  LessonLoadResult r = parseLesson(text, dir, probe);
  EXPECT_TRUE(r.ok()) << problemsText(r) << "in:\n" << text;
  return r.ok() ? std::move(*r.lesson) : Lesson{};
}

// The keys a writer may leave out, with the value the format gives them then.
const std::multimap<std::string, Json> kDefaults = {
    {"model", "homography"}, {"radius", 40},           {"dominant_hand", "right"},
    {"corner", "top_left"},  {"scale", 1},             {"show_from_s", 0},
    {"opacity", 1},          {"loop", true},           {"rate", 1},
    {"start_s", 0},          {"width_px", 3},          {"dash_px", 0},
    {"animation", "none"},   {"period_s", 1},          {"head_px", 16},
    {"size_px", 32},         {"color", "#FFFFFF"},     {"background", "#00000000"},
    {"padding_px", 0},       {"align", "left"},        {"tool", "any"},
    {"tool", "dominant"},    {"scope", "step"},        {"hold_s", 0},
    {"out_of_view_after_s", 0.3},                      {"length_s", 2},
    {"instructions", ""},    {"rotation_deg", Json::array({0, 0, 0})},
    {"border_color", "#00FF00"},                       {"color", "#00FF0040"},
    {"widgets", Json::array({"clock", "path", "speed", "idle", "smoothness", "out_of_view"})},
};

bool isDefault(const std::string& key, const Json& value, const Json& object) {
  if (key == "gap_px") return object.value("dash_px", Json(0)) == value;
  const Json space = {{"type", "key"}, {"key", "space"}};
  if (key == "advance") return value == space || value == Json::array({space});
  const auto [lo, hi] = kDefaults.equal_range(key);
  for (auto it = lo; it != hi; ++it)
    if (it->second == value) return true;
  return false;
}

// Colours compare in either case; one trigger equals a list of one.
bool sameLeaf(const Json& a, const Json& b) {
  if (a.is_number() && b.is_number()) return std::abs(a.get<double>() - b.get<double>()) < 1e-9;
  if (a.is_string() && b.is_string()) {
    std::string x = a.get<std::string>(), y = b.get<std::string>();
    if (x.rfind('#', 0) != 0) return x == y;
    for (auto* s : {&x, &y})
      for (char& c : *s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return x == y;
  }
  return a == b;
}

void expectSameLesson(const Json& source, const Json& written, const std::string& path) {
  if (path.ends_with("/advance") && source.is_array() && source.size() == 1)
    return expectSameLesson(source[0], written, path);
  if (source.is_object()) {
    ASSERT_TRUE(written.is_object()) << path;
    for (const auto& [key, value] : source.items()) {
      if (key == "$schema") continue;
      if (!written.contains(key)) {
        EXPECT_TRUE(isDefault(key, value, source)) << path << "/" << key << " = " << value.dump()
                                           << " was left out, and it is not the default";
        continue;
      }
      expectSameLesson(value, written[key], path + "/" + key);
    }
    for (const auto& [key, value] : written.items())
      EXPECT_TRUE(source.contains(key) || key == "at")  // a HUD on an anchor: its point
          << path << "/" << key << " was written and is not in the source";
    return;
  }
  if (source.is_array()) {
    ASSERT_TRUE(written.is_array()) << path;
    ASSERT_EQ(source.size(), written.size()) << path;
    for (size_t i = 0; i < source.size(); ++i)
      expectSameLesson(source[i], written[i], path + "/" + std::to_string(i));
    return;
  }
  EXPECT_TRUE(sameLeaf(source, written)) << path << ": " << source.dump() << " became "
                                         << written.dump();
}

// Writes `source` as the lesson.json of a fresh folder whose media are empty files, then checks
// the written text against it and that the text is a fixed point.
void checkRoundTrip(const std::string& name, const Json& source, cv::Size reference) {
  const auto dir = test::writeEmptyExampleMedia(name);
  const SizedProbe probe(reference);
  const Lesson lesson = parsed(source.dump(2), dir, probe);
  const std::string text = writeLessonJson(lesson);
  expectSameLesson(source, Json::parse(text), "");
  const Lesson again = parsed(text, dir, probe);
  EXPECT_EQ(writeLessonJson(again), text);
}

TEST(LessonWriter, ExampleSaysWhatTheFileSays) {
  checkRoundTrip("LessonWriter.Example", test::exampleJson(), test::kExampleReferenceSize);
}

TEST(LessonWriter, ExampleWithRealMediaReloads) {
  const auto dir = test::writeExampleLesson("LessonWriter.RealMedia");
  const LessonLoadResult first = loadLesson(dir);
  ASSERT_TRUE(first.ok()) << problemsText(first);
  saveLessonFile(dir, writeLessonJson(*first.lesson));
  const LessonLoadResult second = loadLesson(dir);
  ASSERT_TRUE(second.ok()) << problemsText(second);
  const Lesson& l = *second.lesson;
  EXPECT_EQ(writeLessonJson(l), writeLessonJson(*first.lesson));
  ASSERT_EQ(l.steps.size(), 4u);
  EXPECT_EQ(l.anchors[0].region.outline[0], cv::Point2d(159.5, 89.5));
  EXPECT_EQ(l.anchors[1].region.point, cv::Point2d(560, 300));
  ASSERT_TRUE(l.reference_bands);
  EXPECT_EQ(l.reference_bands->source, std::filesystem::canonical(dir / "bands.json").string());
  const auto& video = std::get<VideoOverlay>(l.steps[0].overlays[0].content);
  EXPECT_EQ(video.media.size, cv::Size(64, 36));
  // Overlays without an id keep their JSON Pointer.
  EXPECT_EQ(l.steps[0].overlays[1].id, "/steps/0/overlays/1");
}

TEST(LessonWriter, TutorialsSayWhatTheirFilesSay) {
  for (const char* name : {"pattern-cutting", "peg-transfer", "intracorporeal-suturing"}) {
    SCOPED_TRACE(name);
    const auto source_dir = test::sourceDir() / "tutorials" / name;
    const Json source = Json::parse(readText(source_dir / "lesson.json"));
    // Empty stand-ins for every file the tutorial names.
    const auto dir = test::scratchDir(std::string("LessonWriter.Tutorial.") + name);
    std::function<void(const Json&)> touch = [&](const Json& j) {
      if (j.is_object())
        for (const auto& [key, value] : j.items()) {
          if ((key == "src" || key == "reference_image") && value.is_string())
            writeText(dir / value.get<std::string>(), "x");
          touch(value);
        }
      if (j.is_array())
        for (const Json& v : j) touch(v);
    };
    touch(source);
    if (source.contains("reference_bands") && source["reference_bands"].is_string())
      std::filesystem::copy_file(source_dir / source["reference_bands"].get<std::string>(),
                                 dir / source["reference_bands"].get<std::string>());
    const SizedProbe probe({1280, 720});
    const Lesson lesson = parsed(source.dump(), dir, probe);
    const std::string text = writeLessonJson(lesson);
    expectSameLesson(source, Json::parse(text), "");
    EXPECT_EQ(writeLessonJson(parsed(text, dir, probe)), text);
  }
}

// Values other than the defaults, for every overlay and trigger type and every optional key.
Json everyNonDefault() {
  Json j = test::exampleJson();
  j["dominant_hand"] = "left";
  j["anchors"].push_back({{"id", "tri"}, {"polygon", {{10, 10}, {60, 12.25}, {30, 50}}},
                          {"model", "translation"}});
  j["targets"].push_back({{"id", "free"}, {"polygon", {{100, 100}, {140, 100}, {120, 130}}}});
  j["instruments"][0]["detector"] = {{"type", "marker"}, {"hue_deg", {340, 20}}};
  j["instruments"][1]["detector"] = {{"type", "model"}, {"src", "images/scissors.png"}};
  j["reference_bands"] = {{"label", "Inline"},
                          {"units", "px"},
                          {"metrics", {{"path_length", {{"good", {nullptr, 3000}}}}}},
                          {"steps", {{"cut", {{"mean_speed", {{"good", {0, 50}},
                                                              {"acceptable", {0, 80}}}}}}}}};
  Json& o = j["steps"][0]["overlays"];
  o[0].update({{"loop", false}, {"rate", 0.5}, {"start_s", 0.25}, {"anchor", "plate"},
               {"show_from_s", 0.5}, {"show_until_s", 3.75}, {"opacity", 0.3}});
  o.push_back({{"type", "hud"}, {"id", "hud2"}, {"anchor", "tray"}, {"scale", 1.5},
               {"out_of_view_after_s", 1}, {"widgets", {"speed", "clock"}}});
  o.push_back({{"type", "hud"}, {"id", "hud3"}, {"corner", "bottom_right"}, {"tools", {"left"}}});
  o.push_back({{"type", "text"}, {"text", "two\nlines \"quoted\" é"}, {"at", {1.5, 2.25}},
               {"align", "right"}, {"color", "#10203040"}});
  o.push_back({{"type", "tip_trail"}, {"tool", "left"}, {"length_s", 4}, {"width_px", 1.5}});
  o.push_back({{"type", "outline"}, {"shape", "arrow"}, {"from", {0, 0}}, {"to", {9, 9}},
               {"head_px", 20}, {"animation", "pulse"}, {"period_s", 2}, {"dash_px", 4},
               {"gap_px", 4}});
  o.push_back({{"type", "model_3d"}, {"src", "models/scissors.glb"}, {"at", {1, 2}},
               {"anchor", "plate"}, {"scale", 2.5}, {"rotation_deg", {10, -20, 30.5}}});
  o.push_back({{"type", "model_3d"}, {"src", "models/scissors.glb"}, {"tool", "right"},
               {"depth_mm", 80}, {"shaft_from", {1279, 0}}, {"elevation_deg", 30}});
  o.push_back({{"type", "model_3d"}, {"src", "models/scissors.glb"}, {"tool", "left"}});
  o.push_back({{"type", "target"}, {"target", "free"}, {"animation", "none"}, {"width_px", 0},
               {"color", "#FF000080"}, {"border_color", "#FF0000"}, {"period_s", 3}});
  j["steps"][1]["advance"] = Json::array(
      {{{"type", "tip_in_target"}, {"target", "free"}, {"tool", "any"}},
       {{"type", "metric"}, {"metric", "bimanual_dexterity"}, {"at_most", -0.5}},
       {{"type", "metric"}, {"metric", "idle_time_pct"}, {"tool", "average"}, {"scope", "task"},
        {"at_least", 12.5}},
       {{"type", "key"}, {"key", "f12"}}});
  j["steps"][2]["advance"] = {{"type", "time"}, {"after_s", 0.125}};
  j["steps"][3].erase("advance");
  j["steps"][3].erase("instructions");
  return j;
}

TEST(LessonWriter, EveryNonDefaultValueSurvives) {
  checkRoundTrip("LessonWriter.NonDefault", everyNonDefault(), test::kExampleReferenceSize);
}

TEST(LessonWriter, TextIsCanonical) {
  const auto dir = test::writeEmptyExampleMedia("LessonWriter.Canonical");
  const test::FakeProbe probe;
  const std::string text = writeLessonJson(parsed(everyNonDefault().dump(), dir, probe));
  // Keys in the documented order, integers without ".0", short values on one line.
  EXPECT_LT(text.find("\"lapar_lesson\""), text.find("\"title\""));
  EXPECT_LT(text.find("\"anchors\""), text.find("\"targets\""));
  EXPECT_LT(text.find("\n  \"overlays\""), text.find("\n  \"steps\""));
  EXPECT_NE(text.find("{\"id\": \"plate\", \"rect\": [160, 90, 320, 180]}"), std::string::npos)
      << text;
  EXPECT_NE(text.find("{\"id\": \"tray\", \"point\": [560, 300], \"radius\": 40, \"model\": "
                      "\"similarity\"}"),
            std::string::npos)
      << text;
  EXPECT_EQ(text.find(".0,"), std::string::npos) << text;
  EXPECT_EQ(text.back(), '\n');
  for (size_t start = 0, end; (end = text.find('\n', start)) != std::string::npos; start = end + 1)
    EXPECT_LE(end - start, 100u) << text.substr(start, end - start);
}

TEST(LessonWriter, EditedValuesAreWritten) {
  const auto dir = test::writeEmptyExampleMedia("LessonWriter.Edited");
  const test::FakeProbe probe;
  Lesson lesson = parsed(test::exampleJson().dump(), dir, probe);
  lesson.title = "Edited";
  lesson.anchors[1].region = pointRegion({100.25, 80}, 33);
  auto& circle = std::get<OutlineOverlay>(lesson.steps[2].overlays[0].content);
  circle.radius_px = 71.5;
  circle.color = Color{1, 0, 0, 0.5f};
  std::swap(lesson.steps[0], lesson.steps[3]);
  const Lesson again = parsed(writeLessonJson(lesson), dir, probe);
  EXPECT_EQ(again.title, "Edited");
  EXPECT_EQ(again.anchors[1].region.point, cv::Point2d(100.25, 80));
  EXPECT_NEAR(cv::norm(again.anchors[1].region.outline[0] - again.anchors[1].region.point), 33,
              1e-9);
  EXPECT_EQ(again.steps[0].id, "finish");
  const auto& c = std::get<OutlineOverlay>(again.steps[2].overlays[0].content);
  EXPECT_EQ(c.radius_px, 71.5);
  EXPECT_NEAR(c.color.a, 128 / 255.0, 1e-6);
}

}  // namespace
}  // namespace lapar
