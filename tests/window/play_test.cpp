// `lapar play` (and `render --window`) under an X server (Xvfb in CI): the lesson plays in a window over a video in
// real time, synthetic key presses (XTest) step through it, Esc ends it, and the composed view
// is recorded to a playable fragmented MP4. Skips when $DISPLAY is not set.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/core/persistence.hpp>
#include <thread>
#include <vector>

#include "media/ffmpeg/video_reader.h"
#include "media/ffmpeg/video_writer.h"
#include "tests/lesson/lesson_fixture.h"
#include "tests/support/test_support.h"
#include "tests/window/x_input.h"

namespace lapar {
namespace {

namespace fs = std::filesystem;

void synth(const fs::path& out, double seconds, int tools) {
  const auto r = test::runLapar({"synth", "--output", out.string(), "--truth", out.string() + ".csv",
                        "--size", "320x180", "--fps", "15", "--seed", "1", "--motion", "pan",
                        "--tools", std::to_string(tools), "--seconds", std::to_string(seconds),
                        "--preset", "ultrafast"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
}

void pressKey(test::XInput& x, const std::string& keysym) {
  const int code = x.keycode(keysym);
  x.key(code, true);
  x.key(code, false);
  x.flush();
}

// A lesson folder (reference frame, lesson.json) beside an input video of `seconds`.
void makeLesson(const fs::path& dir, double seconds, int tools, const std::string& lesson_json) {
  fs::create_directories(dir / "lesson");
  ASSERT_NO_FATAL_FAILURE(synth(dir / "input.mp4", seconds, tools));
  ASSERT_NO_FATAL_FAILURE(synth(dir / "lesson" / "reference.png", 0.04, 0));
  test::writeText(dir / "lesson" / "lesson.json", lesson_json);
}

// `lapar ARGS` on a thread of its own; ready() waits until it has written `ready_file` (the
// tips CSV, written once the lesson is loaded) and gives its window a moment to map.
class BackgroundLapar {
 public:
  BackgroundLapar(std::vector<std::string> args, fs::path ready_file)
      : ready_file_(std::move(ready_file)), thread_([this, args] {
          result_ = test::runLapar(args);
          done_ = true;
        }) {}
  void ready(std::chrono::milliseconds settle) {
    while (!fs::exists(ready_file_) && !done_)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::this_thread::sleep_for(settle);
  }
  const test::CommandResult& join() {
    thread_.join();
    return result_;
  }

 private:
  fs::path ready_file_;
  test::CommandResult result_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

TEST(PlayCommand, KeysStepThroughTheLessonAndTheViewIsRecorded) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no X display (./run test provides Xvfb)";
  const fs::path dir = test::scratchDir("PlayCommand.Keys");
  ASSERT_NO_FATAL_FAILURE(makeLesson(dir, 12.0, 2, R"({
    "lapar_lesson": 1, "title": "Play test", "reference_image": "reference.png",
    "steps": [{"id": "s0", "title": "First", "advance": {"type": "key", "key": "n"}},
              {"id": "s1", "title": "Second"},
              {"id": "s2", "title": "Third"}]})"));
  test::DisplayLock lock;
  BackgroundLapar play({"play", "--lesson", (dir / "lesson").string(), "--input",
                        (dir / "input.mp4").string(), "--record", (dir / "rec.mp4").string()},
                       dir / "rec_tips.csv");
  play.ready(std::chrono::seconds(2));
  test::XInput x;
  x.moveTo(40, 40);  // no window manager: the window sits at the origin, focus follows the pointer
  pressKey(x, "n");
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  pressKey(x, "space");
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  pressKey(x, "Escape");
  const test::CommandResult& result = play.join();
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("step 2/3 \"s1\""), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("(key n)"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("step 3/3 \"s2\""), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("(key space)"), std::string::npos) << result.output;
  // Esc ended it before the 12 s video did; the recording holds what was shown.
  auto reader = VideoReader::open(dir / "rec.mp4");
  int frames = 0;
  while (reader->read()) ++frames;
  EXPECT_GT(frames, 10);
  EXPECT_LT(frames, 12 * 15);
}

// With a one-camera calibration (the synthetic scene's own, `lapar synth --camera`) and the
// shafts' 5.5 mm as their width, the recorded run's tips have depths and its metrics are in mm.
TEST(PlayCommand, ACalibrationGivesTheRecordedRunInMillimetres) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no X display (./run test provides Xvfb)";
  const fs::path dir = test::scratchDir("PlayCommand.Millimetres");
  fs::create_directories(dir / "lesson");
  const auto r = test::runLapar({"synth",
                                 "--output",
                                 (dir / "input.mp4").string(),
                                 "--truth",
                                 (dir / "truth.csv").string(),
                                 "--size",
                                 "320x180",
                                 "--fps",
                                 "15",
                                 "--seed",
                                 "1",
                                 "--motion",
                                 "pan",
                                 "--tools",
                                 "2",
                                 "--seconds",
                                 "4",
                                 "--preset",
                                 "ultrafast",
                                 "--camera",
                                 (dir / "camera.yml").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_NO_FATAL_FAILURE(synth(dir / "lesson" / "reference.png", 0.04, 0));
  test::writeText(dir / "lesson" / "lesson.json", R"({
    "lapar_lesson": 1, "title": "Millimetres", "reference_image": "reference.png",
    "instruments": [{"id": "left", "hand": "left"}, {"id": "right", "hand": "right"}],
    "overlays": [{"type": "hud", "widgets": ["path", "speed"]}],
    "steps": [{"id": "s0", "title": "First"}]})");
  test::DisplayLock lock;
  BackgroundLapar play({"play", "--lesson", (dir / "lesson").string(), "--input",
                        (dir / "input.mp4").string(), "--record", (dir / "rec.mp4").string(),
                        "--calibration", (dir / "camera.yml").string(), "--marker-width-mm", "5.5"},
                       dir / "rec_tips.csv");
  const test::CommandResult& result = play.join();  // the 4 s video ends it
  ASSERT_EQ(result.exit_code, 0) << result.output;
  int located = 0;
  for (const auto& row : test::readCsv(dir / "rec_tips.csv")) {
    if (row[8] != "visible" || row[7].empty()) continue;
    // The scope is 100 mm from the plate and the tips work above it (render --lesson on the
    // same scene: 72-100 mm).
    EXPECT_GT(std::stod(row[7]), 40) << "frame " << row[0];
    EXPECT_LT(std::stod(row[7]), 130) << "frame " << row[0];
    ++located;
  }
  EXPECT_GT(located, 30);
  const std::string metrics = test::readText(dir / "rec_metrics.json");
  EXPECT_NE(metrics.find("\"units\": \"mm\""), std::string::npos) << metrics.substr(0, 200);
}

// A side-by-side stereo input: the window shows, and --record keeps, the left view alone;
// --record-raw keeps both.
TEST(PlayCommand, ASideBySideInputShowsItsLeftView) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no X display (./run test provides Xvfb)";
  const fs::path dir = test::scratchDir("PlayCommand.SideBySide");
  ASSERT_NO_FATAL_FAILURE(makeLesson(dir, 2.0, 2, R"({
    "lapar_lesson": 1, "title": "Stereo", "reference_image": "reference.png",
    "instruments": [{"id": "left", "hand": "left"}, {"id": "right", "hand": "right"}],
    "steps": [{"id": "s0", "title": "First"}]})"));
  {
    auto in = VideoReader::open(dir / "input.mp4");
    auto out = VideoWriter::open(dir / "sbs.mkv",
                                 {.width = 640, .height = 180, .codec = VideoCodec::kFfv1});
    while (auto f = in->read()) {
      cv::Mat both;
      cv::hconcat(f->image, f->image, both);
      out->write(Frame{f->pts_us, f->index, both, {}});
    }
    out->close();
  }
  {
    cv::FileStorage fs((dir / "stereo.yml").string(), cv::FileStorage::WRITE);
    const cv::Matx33d k(250, 0, 160, 0, 250, 90, 0, 0, 1);
    fs << "M1" << cv::Mat(k) << "D1" << cv::Mat::zeros(1, 5, CV_64F) << "M2" << cv::Mat(k) << "D2"
       << cv::Mat::zeros(1, 5, CV_64F) << "R" << cv::Mat(cv::Matx33d::eye()) << "T"
       << cv::Mat(cv::Vec3d(-5, 0, 0));
  }
  test::DisplayLock lock;
  BackgroundLapar play(
      {"play", "--lesson", (dir / "lesson").string(), "--input", (dir / "sbs.mkv").string(),
       "--stereo", "side-by-side", "--calibration", (dir / "stereo.yml").string(), "--record",
       (dir / "rec.mp4").string(), "--record-raw", (dir / "raw.mp4").string()},
      dir / "rec_tips.csv");
  const test::CommandResult& result = play.join();  // the 2 s video ends it
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_EQ(VideoReader::open(dir / "rec.mp4")->info().width, 320);
  EXPECT_EQ(VideoReader::open(dir / "raw.mp4")->info().width, 640);
  EXPECT_GT(test::readCsv(dir / "rec_tips.csv").size(), 20u);
}

// The largest step between consecutive frames' timestamps in a recording, in seconds.
double largestGapS(const fs::path& video) {
  auto reader = VideoReader::open(video);
  int64_t last = -1, gap = 0;
  while (auto frame = reader->read()) {
    if (last >= 0) gap = std::max(gap, frame->pts_us - last);
    last = frame->pts_us;
  }
  return gap / 1e6;
}

TEST(PlayCommand, PausingTheLessonPausesTheVideoAndTheViewStaysLive) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no X display (./run test provides Xvfb)";
  const fs::path dir = test::scratchDir("PlayCommand.Pause");
  ASSERT_NO_FATAL_FAILURE(makeLesson(dir, 12.0, 0, R"({
    "lapar_lesson": 1, "title": "Pause test", "reference_image": "reference.png",
    "steps": [{"id": "s0", "title": "First"}, {"id": "s1", "title": "Second"}]})"));
  test::DisplayLock lock;
  BackgroundLapar play({"play", "--lesson", (dir / "lesson").string(), "--input",
                        (dir / "input.mp4").string(), "--record", (dir / "rec.mp4").string(),
                        "--record-raw", (dir / "raw.mp4").string()},
                       dir / "rec_tips.csv");
  play.ready(std::chrono::seconds(2));
  test::XInput x;
  x.moveTo(40, 40);
  pressKey(x, "p");
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  pressKey(x, "Right");  // keys still work while paused
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  pressKey(x, "p");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  pressKey(x, "Escape");
  const test::CommandResult& result = play.join();
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("step 2/2 \"s1\""), std::string::npos) << result.output;
  // The camera's view has a hole where the video waited (3 s); the composed view went on
  // showing the held frame. Its bar is 2 s, not one frame: a machine busy on every core (the
  // sanitizer run) starved it of 1.7 s once, and a frozen view would leave the whole pause.
  EXPECT_GT(largestGapS(dir / "raw.mp4"), 2.5);
  EXPECT_LT(largestGapS(dir / "rec.mp4"), 2.0);
}

TEST(RenderWindow, KeysPressedInTheWindowDriveTheLesson) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no X display (./run test provides Xvfb)";
  const fs::path dir = test::scratchDir("RenderWindow.Keys");
  ASSERT_NO_FATAL_FAILURE(makeLesson(dir, 60.0, 0, R"({
    "lapar_lesson": 1, "title": "Render keys", "reference_image": "reference.png",
    "steps": [{"id": "s0", "title": "First", "advance": {"type": "key", "key": "n"}},
              {"id": "s1", "title": "Second"}]})"));  // 60 s: long enough to press keys
  test::DisplayLock lock;
  BackgroundLapar render({"render", "--lesson", (dir / "lesson").string(), "--input",
                          (dir / "input.mp4").string(), "--output", (dir / "out.mp4").string(),
                          "--window", "--preset", "ultrafast"},
                         dir / "out_tips.csv");
  render.ready(std::chrono::seconds(1));
  test::XInput x;
  x.moveTo(40, 40);
  pressKey(x, "n");
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  pressKey(x, "Escape");
  const test::CommandResult& result = render.join();
  ASSERT_FALSE(result.output.find("wrote 900 frames") != std::string::npos)
      << "the render ended before the keys came: " << result.output;
  EXPECT_EQ(result.exit_code, 130) << result.output;  // Esc stops it like Ctrl-C
  EXPECT_NE(result.output.find("step 2/2 \"s1\""), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("(key n)"), std::string::npos) << result.output;
}

}  // namespace
}  // namespace lapar
