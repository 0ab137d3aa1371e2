// `lapar render --lesson`: a lesson played off-screen over a `lapar synth` video, anchored on
// the plate (the reference frame is frame 0 of the same scene without instruments): steps
// advance on time and on a scripted key, and not on "all instruments out of view" while the
// tracked instruments are in view; the clip is drawn where the lesson puts it; the
// training-run outputs (with the tracked tips) are written beside the video. A bad lesson
// fails before anything is rendered, listing every problem. The bundled tutorials pass
// `lapar lesson check` once their media are made by tutorials/make_media.sh.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "media/ffmpeg/video_reader.h"
#include "tests/lesson/lesson_fixture.h"
#include "tests/support/suite_fixture.h"
#include "tests/support/test_support.h"

namespace lapar {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using nlohmann::json;

void synth(const fs::path& out, double seconds, int tools) {
  const auto r = test::runLapar({"synth", "--output", out.string(), "--truth", out.string() + ".csv",
                        "--size", "320x180", "--fps", "15", "--seed", "1", "--motion", "pan",
                        "--tools", std::to_string(tools), "--seconds", std::to_string(seconds),
                        "--preset", "ultrafast"});
  test::require(r.exit_code == 0, "lapar synth: " + r.output);
}

json lessonJson() {
  return json::parse(R"({
    "lapar_lesson": 1, "title": "Render test", "reference_image": "reference.png",
    "anchors": [{"id": "plate", "rect": [80, 40, 160, 100]}],
    "instruments": [{"id": "left", "hand": "left"}, {"id": "right", "hand": "right"}],
    "overlays": [{"type": "hud", "widgets": ["clock"], "corner": "top_right"}],
    "steps": [
      {"id": "watch", "title": "Watch",
       "overlays": [{"type": "video", "src": "clips/demo.mp4", "rect": [8, 8, 96, 54]}],
       "advance": {"type": "time", "after_s": 0.5}},
      {"id": "cut", "title": "Cut",
       "overlays": [{"type": "outline", "anchor": "plate", "shape": "circle",
                     "center": [160, 90], "radius_px": 30, "color": "#00FFFF"}],
       "advance": {"type": "key", "key": "n"}},
      {"id": "out", "title": "Out", "advance": {"type": "all_out_of_view", "hold_s": 0.25}}
    ]})");
}

class LessonRender : public test::SuiteFixture<LessonRender> {
 public:
  static void SetUpSuite() {
    dir_ = new fs::path(test::suiteScratchDir("LessonRender"));
    synth(*dir_ / "input.mp4", 2.0, 2);
    synth(*dir_ / "reference.png", 0.04, 0);
  }
  static void TearDownTestSuite() { delete dir_; }

  static fs::path lessonDir(const std::string& name, const json& lesson) {
    const fs::path dir = *dir_ / name;
    fs::create_directories(dir);
    fs::copy_file(*dir_ / "reference.png", dir / "reference.png",
                  fs::copy_options::overwrite_existing);
    test::writeTestClip(dir / "clips" / "demo.mp4", {96, 54}, 10);
    test::writeText(dir / "lesson.json", lesson.dump(2));
    return dir;
  }
  static fs::path* dir_;
};
fs::path* LessonRender::dir_ = nullptr;

// Mean absolute difference of two BGR frames over `rect`.
double meanDiff(const cv::Mat& a, const cv::Mat& b, const cv::Rect& rect) {
  cv::Mat d;
  cv::absdiff(a(rect), b(rect), d);
  const cv::Scalar m = cv::mean(d);
  return (m[0] + m[1] + m[2]) / 3;
}

cv::Mat frameAt(const fs::path& video, int index) {
  auto reader = VideoReader::open(video);
  for (int i = 0; i < index; ++i) reader->read();
  return reader->read()->image;
}

TEST_F(LessonRender, PlaysTheLessonAndWritesTheTrainingRunOutputs) {
  const fs::path lesson = lessonDir("good", lessonJson());
  const fs::path out = *dir_ / "good" / "run.mp4";
  const auto r = test::runLapar({"render", "--lesson", lesson.string(), "--input",
                        (*dir_ / "input.mp4").string(), "--output", out.string(), "--keys",
                        "1.23=n", "--preset", "ultrafast"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("lesson: step 2/3 \"cut\" at 0.53 s (time 0.5 s)"));
  EXPECT_THAT(r.output, HasSubstr("lesson: step 3/3 \"out\" at 1.27 s (key n)"));
  // Both instruments stay in view in this scene: the last step must not end.
  EXPECT_THAT(r.output, Not(HasSubstr("lesson: finished")));

  const std::string tips = test::readText(*dir_ / "good" / "run_tips.csv");
  EXPECT_EQ(tips.substr(0, tips.find('\n')),
            "frame,t_s,tool,x_px,y_px,x_mm,y_mm,z_mm,state,confidence");
  EXPECT_THAT(tips, HasSubstr(",left,"));
  EXPECT_THAT(tips, HasSubstr(",right,"));
  EXPECT_THAT(tips, HasSubstr(",visible,"));
  const json metrics = json::parse(test::readText(*dir_ / "good" / "run_metrics.json"));
  ASSERT_EQ(metrics["steps"].size(), 3u);
  EXPECT_EQ(metrics["steps"][1]["id"], "cut");
  EXPECT_NEAR(metrics["steps"][1]["t_start_s"].get<double>(), 0.533, 0.01);
  EXPECT_THAT(test::readText(*dir_ / "good" / "run_report.html"), HasSubstr("<html"));

  // Frame 4 (0.27 s): the clip is drawn in its rect (scaled from the 320x180 reference frame),
  // and the video is left alone away from the overlays.
  const cv::Mat in = frameAt(*dir_ / "input.mp4", 4), shown = frameAt(out, 4);
  EXPECT_GT(meanDiff(in, shown, {12, 12, 88, 46}), 25);
  EXPECT_LT(meanDiff(in, shown, {200, 60, 60, 40}), 4);
}

TEST_F(LessonRender, BadLessonFailsListingEveryProblem) {
  json lesson = lessonJson();
  lesson["steps"][0]["overlays"][0]["src"] = "clips/missing.mp4";
  lesson["steps"][1]["overlays"][0]["anchor"] = "plat";
  const fs::path dir = lessonDir("bad", lesson);
  const fs::path out = *dir_ / "bad" / "run.mp4";
  const auto r = test::runLapar({"render", "--lesson", dir.string(), "--input",
                        (*dir_ / "input.mp4").string(), "--output", out.string()});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("lesson.json:/steps/0/overlays/0/src: file "
                                  "\"clips/missing.mp4\" does not exist"));
  EXPECT_THAT(r.output, HasSubstr("lesson.json:/steps/1/overlays/0/anchor: anchor \"plat\""));
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(LessonRender, BadKeysAreUsageErrors) {
  const fs::path dir = lessonDir("keys", lessonJson());
  const auto r = test::runLapar({"render", "--lesson", dir.string(), "--input",
                        (*dir_ / "input.mp4").string(), "--output",
                        (*dir_ / "keys" / "run.mp4").string(), "--keys", "1=nokey"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--keys '1=nokey': unknown key \"nokey\""));
}

TEST(Tutorials, EveryTutorialPassesLessonCheckWithItsMadeMedia) {
  const fs::path dest = test::scratchDir("Tutorials.Check");
  const fs::path tutorials = test::sourceDir() / "tutorials";
  const std::vector<std::string> names{"pattern-cutting", "peg-transfer",
                                       "intracorporeal-suturing"};
  for (const auto& name : names) {
    fs::create_directories(dest / name);
    fs::copy_file(tutorials / name / "lesson.json", dest / name / "lesson.json",
                  fs::copy_options::overwrite_existing);
  }
  const auto made = test::runCommand(
      {(tutorials / "make_media.sh").string(), test::laparBinary().string(), dest.string()}, 600);
  ASSERT_EQ(made.exit_code, 0) << made.output;
  for (const auto& name : names) {
    const auto r = test::runLapar({"lesson", "check", (dest / name).string()}, 120);
    EXPECT_EQ(r.exit_code, 0) << name << ":\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr("ok: ")) << name;
  }
}

}  // namespace
}  // namespace lapar
