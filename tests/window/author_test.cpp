// `lapar author` under an X server (Xvfb in CI), driven by synthetic input (XTest): a lesson is
// made with the mouse and keys (an anchor tracked while the video plays, outlines, text, a
// second step typed in, undo / redo), saved, checked, reopened and saved again unchanged; the
// unsaved-changes question; and a crash at each point of a save leaves a whole lesson.
// The editor's --ui-map says where its widgets are and what state it is in, so the clicks aim
// at real widgets and the test waits for the editor instead of sleeping blindly.
// Screenshots go to the build tree, and to docs/editor/ with LAPAR_UPDATE_DOCS=1.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "app/session/lesson_detectors.h"
#include "lesson/format/lesson_loader.h"
#include "lesson/format/lesson_writer.h"
#include "media/ffmpeg/video_writer.h"
#include "tests/support/test_support.h"
#include "tests/tracking/tool_test_scenes.h"
#include "tests/window/ui_map.h"
#include "tests/window/x_input.h"
#include "tracking/tools/marker_detector.h"

namespace lapar {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using namespace std::chrono_literals;

void synth(const fs::path& out, double seconds) {
  const auto r = test::runLapar({"synth", "--output", out.string(), "--truth", out.string() + ".csv",
                                 "--size", "640x360", "--fps", "15", "--seed", "1", "--motion",
                                 "pan", "--tools", "2", "--seconds", std::to_string(seconds),
                                 "--preset", "ultrafast"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
}

std::string problemsOf(const fs::path& dir) {
  const LessonLoadResult r = loadLesson(dir);
  std::string text;
  for (const auto& p : r.problems) text += p.toString() + "\n";
  return r.ok() ? "" : text.empty() ? "not ok" : text;
}

// One `lapar author` process and the synthetic input aimed at it.
class Editor {
 public:
  Editor(const fs::path& dir, const fs::path& video, const std::string& env = "")
      : map_(dir / "ui_map.json"), shots_(dir / "shots") {
    fs::remove(map_.path());
    std::vector<std::string> argv = {"env"};
    if (!env.empty()) argv.push_back(env);
    for (const std::string& a :
         {test::laparBinary().string(), std::string("author"), std::string("--lesson"),
          (dir / "lesson").string(), std::string("--input"), video.string(),
          std::string("--ui-map"), map_.path().string(), std::string("--screenshot-dir"),
          shots_.string()})
      argv.push_back(a);
    thread_ = std::thread([this, argv] {
      result_ = test::runCommand(argv, 240);
      done_ = true;
    });
    waitFor([](const Json&) { return true; }, "the editor's first frame");
    x_.moveTo(5, 5);  // no window manager: focus follows the pointer, the window is at 0,0
    std::this_thread::sleep_for(300ms);
  }
  ~Editor() {
    if (thread_.joinable()) thread_.join();
  }

  // The editor's current map (widgets, view, state); {} while it has none.
  Json map() const { return map_.read(); }
  Json state() const { return map().value("state", Json()); }
  bool done() const { return done_; }

  void waitFor(const std::function<bool(const Json&)>& ready, const std::string& what) {
    if (map_.waitFor(ready, done_)) return;
    ADD_FAILURE() << "timed out waiting for " << what << "\n" << map().dump() << "\n" << result_.output;
  }
  void waitForState(const std::string& key, const Json& value) {
    waitFor([&](const Json& m) { return m["state"].value(key, Json()) == value; },
            key + " = " + value.dump());
  }
  // Waits until the document has changed since `revision`.
  void waitForEdit(int64_t revision) {
    waitFor([&](const Json& m) { return m["state"]["revision"].get<int64_t>() > revision; },
            "an edit after revision " + std::to_string(revision));
  }
  int64_t revision() const { return state().value("revision", int64_t{-1}); }

  cv::Point2d centre(const std::string& widget) {
    Json w;
    waitFor([&](const Json& m) { return m["widgets"].contains(widget); }, "widget " + widget);
    w = map()["widgets"][widget];
    return {w[0].get<double>() + w[2].get<double>() / 2, w[1].get<double>() + w[3].get<double>() / 2};
  }
  // Screen position of a point of the video frame (pixel centres at integers).
  cv::Point2d onView(double x, double y) { return map_.onView(x, y); }

  // Until the editor has drawn `n` more frames (it samples keys and buttons once a frame, and a
  // loaded machine may take a while to draw one).
  void waitFrames(int n) {
    const int64_t start = state().value("frame", int64_t{0});
    const auto until = std::chrono::steady_clock::now() + 10s;
    while (std::chrono::steady_clock::now() < until && !done_ &&
           state().value("frame", int64_t{0}) < start + n)
      std::this_thread::sleep_for(10ms);
  }
  void move(const cv::Point2d& p) {
    x_.moveTo(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
    x_.flush();
    waitFrames(2);
  }
  void click(const cv::Point2d& p) {
    move(p);
    x_.button(1, true);
    x_.flush();
    waitFrames(2);
    x_.button(1, false);
    x_.flush();
    waitFrames(2);
  }
  void click(const std::string& widget) { click(centre(widget)); }
  void drag(const cv::Point2d& from, const cv::Point2d& to) {
    move(from);
    x_.button(1, true);
    x_.flush();
    waitFrames(2);
    for (int i = 1; i <= 6; ++i) move(from + (to - from) * (i / 6.0));
    x_.button(1, false);
    x_.flush();
    waitFrames(2);
  }
  // Holds each key a moment: the editor samples keys once a frame.
  void key(const std::string& keysym, const std::vector<std::string>& mods = {}) {
    for (const auto& m : mods) x_.key(x_.keycode(m), true);
    x_.flush();
    if (!mods.empty()) waitFrames(1);
    x_.key(x_.keycode(keysym), true);
    x_.flush();
    waitFrames(2);
    x_.key(x_.keycode(keysym), false);
    for (const auto& m : mods) x_.key(x_.keycode(m), false);
    x_.flush();
    waitFrames(2);
  }
  void type(const std::string& text) {
    for (const char c : text) {
      const std::map<char, std::string> named = {
          {' ', "space"}, {'/', "slash"}, {'.', "period"}, {'-', "minus"}, {'_', "minus"}};
      const bool shift = std::isupper(static_cast<unsigned char>(c)) || c == '_';
      const std::string sym = named.count(c) ? named.at(c)
                                             : std::string(1, static_cast<char>(std::tolower(c)));
      key(sym, shift ? std::vector<std::string>{"Shift_L"} : std::vector<std::string>{});
    }
  }
  // F12, and the file it wrote.
  fs::path screenshot() {
    const int before = state().value("screenshots", 0);
    key("F12");
    waitForState("screenshots", before + 1);
    return shots_ / ("editor-" + std::to_string(before + 1) + ".png");
  }
  test::CommandResult finish() {
    if (thread_.joinable()) thread_.join();
    return result_;
  }

 private:
  test::UiMap map_;
  fs::path shots_;
  test::XInput x_;
  std::thread thread_;
  std::atomic<bool> done_{false};
  test::CommandResult result_;
};

// Keeps a screenshot in the build tree, and in docs/editor/ (under 300 KB) when asked.
void keepScreenshot(const fs::path& shot, const std::string& name, bool for_docs = true) {
  ASSERT_TRUE(fs::exists(shot)) << shot;
  const cv::Mat image = cv::imread(shot.string());
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 1600);
  fs::create_directories(test::binaryDir() / "editor");
  fs::copy_file(shot, test::binaryDir() / "editor" / (name + ".png"),
                fs::copy_options::overwrite_existing);
  const char* update = std::getenv("LAPAR_UPDATE_DOCS");
  if (!for_docs || !update || std::string(update) != "1") return;
  const fs::path doc = test::sourceDir() / "docs" / "editor" / (name + ".png");
  fs::create_directories(doc.parent_path());
  // Fewer colour levels first (the UI's flat colours do not mind), smaller only if need be: the
  // text stays readable.
  const std::pair<double, int> tries[] = {{1.0, 8}, {1.0, 16}, {1.0, 24}, {0.9, 24}, {0.8, 32}};
  for (const auto& [scale, step] : tries) {
    cv::Mat out;
    cv::resize(image, out, {}, scale, scale, cv::INTER_AREA);
    out.forEach<cv::Vec3b>([step = step](cv::Vec3b& p, const int*) {
      for (int c = 0; c < 3; ++c) p[c] = cv::saturate_cast<uchar>(p[c] / step * step + step / 2);
    });
    cv::imwrite(doc.string(), out, {cv::IMWRITE_PNG_COMPRESSION, 9});
    if (fs::file_size(doc) <= 300 * 1024) break;
  }
}

TEST(AuthorCommand, MakeALessonSaveItAndReopenIt) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no X display (./run test provides Xvfb)";
  const fs::path dir = test::scratchDir("AuthorCommand.RoundTrip");
  ASSERT_NO_FATAL_FAILURE(synth(dir / "input.mp4", 4.0));
  test::DisplayLock lock;
  {
    Editor e(dir, dir / "input.mp4");
    EXPECT_EQ(e.state()["steps"], 1);
    // An anchor on the plate, then tracked while the video plays.
    e.click("tool.Anchor rect");
    int64_t r = e.revision();
    e.drag(e.onView(150, 80), e.onView(490, 290));
    e.waitForEdit(r);
    EXPECT_EQ(e.state()["anchors"], 1);
    e.click("play");
    std::this_thread::sleep_for(1500ms);
    e.click("play");  // pause
    e.waitForState("playing", false);
    EXPECT_GT(e.state()["pts_us"].get<int64_t>(), 500'000);
    EXPECT_EQ(e.state()["anchor_status"], Json::array({"tracking"})) << e.map().dump();
    // Outlines on the anchor: a circle, a polyline, an arrow; a caption.
    e.click("tool.Circle");
    r = e.revision();
    e.drag(e.onView(320, 185), e.onView(380, 185));
    e.waitForEdit(r);
    e.click("tool.Polyline");
    r = e.revision();
    e.click(e.onView(200, 300));
    e.click(e.onView(320, 320));
    e.click(e.onView(440, 300));
    e.key("Return");
    e.waitForEdit(r);
    e.click("tool.Arrow");
    r = e.revision();
    e.drag(e.onView(520, 60), e.onView(430, 140));
    e.waitForEdit(r);
    e.click("tool.Text");
    r = e.revision();
    e.click(e.onView(30, 20));
    e.waitForEdit(r);
    // A HUD throughout the lesson, with one more widget ticked.
    e.click("step.all");
    r = e.revision();
    e.click("overlay.add_hud");
    e.waitForEdit(r);
    r = e.revision();
    e.click("hud.smoothness");
    e.waitForEdit(r);
    e.click("step.0");
    e.click("overlay.0");  // the circle: the inspector and its handles
    keepScreenshot(e.screenshot(), "overlays");
    // A second step with a typed title; undo and redo the typing.
    r = e.revision();
    e.click("step.add");
    e.waitForEdit(r);
    e.click("step.title");
    e.key("a", {"Control_L"});
    e.type("cut here");
    e.key("Return");
    e.click(e.onView(630, 350));  // leave the field: its edit is one undo step
    r = e.revision();
    e.key("z", {"Control_L"});
    e.waitForEdit(r);
    r = e.revision();
    e.key("y", {"Control_L"});
    e.waitForEdit(r);
    keepScreenshot(e.screenshot(), "steps");
    e.key("s", {"Control_L"});
    e.waitForState("dirty", false);
    // The saved lesson previewed from its first step, tracked and played by the player.
    e.click("step.0");
    e.click("preview");
    e.waitForState("preview", true);
    std::this_thread::sleep_for(1500ms);
    keepScreenshot(e.screenshot(), "preview");
    e.key("Escape");
    e.waitForState("preview", false);
    e.key("q", {"Control_L"});
    const auto result = e.finish();
    ASSERT_EQ(result.exit_code, 0) << result.output;
  }
  const fs::path lesson = dir / "lesson";
  ASSERT_EQ(problemsOf(lesson), "");
  const Lesson l = readLesson(lesson);
  ASSERT_EQ(l.anchors.size(), 1u);
  EXPECT_EQ(l.anchors[0].region.shape, RegionShape::kRect);
  const cv::Rect2d box = boundingBox(l.anchors[0].region.outline);
  EXPECT_NEAR(box.x, 149.5, 2);
  EXPECT_NEAR(box.y, 79.5, 2);
  EXPECT_NEAR(box.width, 340, 3);
  EXPECT_NEAR(box.height, 210, 3);
  ASSERT_EQ(l.steps.size(), 2u);
  EXPECT_EQ(l.steps[1].title, "cut here");
  ASSERT_EQ(l.steps[0].overlays.size(), 4u);
  const auto& circle = std::get<OutlineOverlay>(l.steps[0].overlays[0].content);
  EXPECT_EQ(circle.shape, OutlineShape::kCircle);
  EXPECT_EQ(l.steps[0].overlays[0].anchor, "anchor1");
  EXPECT_NEAR(circle.radius_px, 60, 6);  // drawn after the camera moved: the anchor's frame
  EXPECT_EQ(std::get<OutlineOverlay>(l.steps[0].overlays[1].content).points.size(), 3u);
  EXPECT_EQ(std::get<OutlineOverlay>(l.steps[0].overlays[2].content).shape, OutlineShape::kArrow);
  EXPECT_EQ(std::get<TextOverlay>(l.steps[0].overlays[3].content).text, "Text");
  ASSERT_EQ(l.overlays.size(), 1u);
  EXPECT_EQ(std::get<HudOverlay>(l.overlays[0].content).widgets.size(), 5u);
  const std::string saved = test::readText(lesson / kLessonFileName);
  EXPECT_EQ(saved, writeLessonJson(l));
  // Reopened and saved again without a change, the file is the same.
  {
    Editor e(dir, dir / "input.mp4");
    EXPECT_EQ(e.state()["dirty"], false);
    EXPECT_EQ(e.state()["anchors"], 1);
    keepScreenshot(e.screenshot(), "reopened", false);
    e.key("s", {"Control_L"});
    e.waitFor([&](const Json&) { return fs::exists(lesson / kLessonBackupName); }, "the backup");
    e.key("q", {"Control_L"});
    ASSERT_EQ(e.finish().exit_code, 0);
  }
  EXPECT_EQ(Json::parse(test::readText(lesson / kLessonFileName)), Json::parse(saved));
  EXPECT_EQ(test::readText(lesson / kLessonBackupName), saved);
}

// A small valid lesson in dir/lesson, made on the input's first frame.
void writeLesson(const fs::path& dir, const std::string& folder = "lesson",
                 const std::string& title = "Before") {
  fs::create_directories(dir / folder);
  const auto r = test::runLapar({"synth", "--output", (dir / folder / "reference.png").string(),
                                 "--truth", (dir / "ref.csv").string(), "--size", "640x360",
                                 "--seconds", "0.04", "--seed", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  test::writeText(dir / folder / kLessonFileName, R"({
    "lapar_lesson": 1, "title": ")" + title + R"(", "reference_image": "reference.png",
    "steps": [{"id": "s0", "title": "First"}]})");
}

TEST(AuthorCommand, OpenAnotherLessonAddAPictureMoveScaleAndTurnIt) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no X display (./run test provides Xvfb)";
  const fs::path dir = test::scratchDir("AuthorCommand.Open");
  ASSERT_NO_FATAL_FAILURE(synth(dir / "input.mp4", 2.0));
  ASSERT_NO_FATAL_FAILURE(writeLesson(dir));
  ASSERT_NO_FATAL_FAILURE(writeLesson(dir, "other", "Other"));
  cv::imwrite((dir / "pic.png").string(), cv::Mat(40, 60, CV_8UC3, cv::Scalar(40, 200, 240)));
  test::DisplayLock lock;
  Editor e(dir, dir / "input.mp4");
  EXPECT_EQ(e.state()["title"], "Before");
  e.key("o", {"Control_L"});
  e.waitFor([](const Json& m) { return m["widgets"].contains("modal.open"); }, "the open dialog");
  e.key("a", {"Control_L"});
  e.type(fs::relative(dir / "other", fs::current_path()).string());
  e.key("Return");
  e.waitForState("title", "Other");
  e.click("add_media");
  e.waitFor([](const Json& m) { return m["widgets"].contains("modal.media"); }, "the media dialog");
  int64_t r = e.revision();
  e.type(fs::relative(dir / "pic.png", fs::current_path()).string());
  e.key("Return");
  e.waitForEdit(r);
  // Placed in the middle, a quarter of the frame wide: 160x90 at (240, 135).
  r = e.revision();
  e.drag(e.onView(320, 180), e.onView(370, 180));
  e.waitForEdit(r);
  r = e.revision();
  const cv::Point2d scale = e.centre("handle.scale");
  e.drag(scale, scale + cv::Point2d(60, 33.75));
  e.waitForEdit(r);
  const Lesson scaled = [&] {
    e.key("s", {"Control_L"});
    e.waitForState("dirty", false);
    return readLesson(dir / "other");
  }();
  r = e.revision();
  const cv::Point2d turn = e.centre("handle.rotate");
  e.drag(turn, turn + cv::Point2d(80, 0));
  e.waitForEdit(r);
  keepScreenshot(e.screenshot(), "picture");
  e.key("s", {"Control_L"});
  e.waitForState("dirty", false);
  e.key("q", {"Control_L"});
  ASSERT_EQ(e.finish().exit_code, 0);

  EXPECT_TRUE(fs::exists(dir / "other" / "images" / "pic.png"));  // copied into the lesson
  ASSERT_EQ(scaled.steps[0].overlays.size(), 1u);
  const auto& image = std::get<ImageOverlay>(scaled.steps[0].overlays[0].content);
  EXPECT_EQ(image.media.src, "images/pic.png");
  ASSERT_TRUE(image.placement.rect);
  const cv::Rect2d rect = *image.placement.rect;
  EXPECT_GT(rect.width, 170);  // scaled up about its centre, which moved right by ~50 px
  EXPECT_NEAR(rect.width / rect.height, 160.0 / 90.0, 0.02);
  EXPECT_NEAR(rect.x + rect.width / 2, 370, 4);
  EXPECT_NEAR(rect.y + rect.height / 2, 180, 4);
  const Lesson turned = readLesson(dir / "other");
  const auto& placement = std::get<ImageOverlay>(turned.steps[0].overlays[0].content).placement;
  EXPECT_FALSE(placement.rect);  // turned: saved as corners
  const cv::Point2d top = placement.corners[1] - placement.corners[0];
  EXPECT_GT(std::abs(top.y), 5) << "the top edge should no longer be level";
  EXPECT_EQ(test::readText(dir / "lesson" / kLessonFileName).find("Other"), std::string::npos);
}

TEST(AuthorCommand, QuittingWithUnsavedChangesAsks) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no X display (./run test provides Xvfb)";
  const fs::path dir = test::scratchDir("AuthorCommand.Unsaved");
  ASSERT_NO_FATAL_FAILURE(synth(dir / "input.mp4", 2.0));
  ASSERT_NO_FATAL_FAILURE(writeLesson(dir));
  const std::string before = test::readText(dir / "lesson" / kLessonFileName);
  test::DisplayLock lock;
  Editor e(dir, dir / "input.mp4");
  const int64_t r = e.revision();
  e.click("step.add");
  e.waitForEdit(r);
  e.key("q", {"Control_L"});
  e.click("modal.cancel");  // waits for the question first
  std::this_thread::sleep_for(500ms);
  EXPECT_FALSE(e.done());
  EXPECT_EQ(e.state()["steps"], 2);
  e.key("q", {"Control_L"});
  keepScreenshot(e.screenshot(), "unsaved");
  e.click("modal.discard");
  const auto result = e.finish();
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_EQ(test::readText(dir / "lesson" / kLessonFileName), before);
}

TEST(AuthorCommand, ACrashWhileSavingNeverLeavesABrokenLesson) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no X display (./run test provides Xvfb)";
  const fs::path dir = test::scratchDir("AuthorCommand.Crash");
  ASSERT_NO_FATAL_FAILURE(synth(dir / "input.mp4", 2.0));
  test::DisplayLock lock;
  for (const std::string stage : {"half", "synced", "backup", "replaced"}) {
    SCOPED_TRACE(stage);
    ASSERT_NO_FATAL_FAILURE(writeLesson(dir));
    const std::string before = test::readText(dir / "lesson" / kLessonFileName);
    Editor e(dir, dir / "input.mp4", "LAPAR_AUTHOR_CRASH_IN_SAVE=" + stage);
    const int64_t r = e.revision();
    e.click("step.add");
    e.waitForEdit(r);
    e.key("s", {"Control_L"});
    const auto result = e.finish();
    EXPECT_EQ(result.exit_code, 86) << result.output;  // the hook ended it mid-save
    EXPECT_EQ(problemsOf(dir / "lesson"), "");
    const Lesson l = readLesson(dir / "lesson");
    EXPECT_EQ(l.steps.size(), stage == "replaced" ? 2u : 1u);
    if (stage == "backup" || stage == "replaced") {
      EXPECT_EQ(test::readText(dir / "lesson" / kLessonBackupName), before);
    }
    fs::remove(dir / "lesson" / kLessonBackupName);
  }
}

// The instrument a lesson tracks, and its colour marker calibrated on the video: the left hand
// added, "Colour marker" chosen, a rectangle dragged on the green band and a click on the tip;
// a rectangle on tissue is refused with the reason and changes nothing; the band width typed
// in. The saved lesson's detector finds the band and puts the tip within 2 px of where it is.
TEST(AuthorCommand, AnInstrumentsMarkerIsCalibratedOnTheVideo) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no X display (./run test provides Xvfb)";
  const fs::path dir = test::scratchDir("AuthorCommand.Marker");
  const test::DrawnTool tool = test::bandedTool({300, 190}, {-400, 60}, {60, 190, 50});
  {
    auto writer = VideoWriter::open(
        dir / "bands.mkv",
        {.width = 640, .height = 360, .codec = VideoCodec::kFfv1, .lossless_rgb = true});
    for (int i = 0; i < 3; ++i) {
      cv::Mat frame = test::tissue({640, 360}, 40);
      test::drawTool(frame, tool);
      writer->write(Frame{i * 1000000LL / 30, i, frame, {}});
    }
    writer->close();
  }
  ASSERT_NO_FATAL_FAILURE(writeLesson(dir));
  test::DisplayLock lock;
  {
    Editor e(dir, dir / "bands.mkv");
    int64_t r = e.revision();
    e.click("instrument.add_left");
    e.waitForState("instruments", 1);
    e.click("instrument.detector.marker");
    e.waitForEdit(r);
    // Tissue first: refused, nothing changes.
    r = e.revision();
    e.click("instrument.sample");
    e.drag(e.onView(520, 60), e.onView(540, 80));
    e.waitFor(
        [](const Json& m) { return !m["state"]["marker"]["message"].get<std::string>().empty(); },
        "the tissue pick's check");
    EXPECT_FALSE(e.state()["marker"]["ok"].get<bool>());
    EXPECT_EQ(e.revision(), r);
    // The band, then the tip.
    const cv::Point2d c = test::bandCentre(tool);
    e.drag(e.onView(c.x - 4, c.y - 3), e.onView(c.x + 4, c.y + 3));
    e.waitFor([](const Json& m) { return m["state"]["marker"]["ok"].get<bool>(); },
              "the band found");
    e.click(e.onView(tool.tip.x, tool.tip.y));
    e.waitForState("tool", 0);
    EXPECT_TRUE(e.state()["marker"]["ok"].get<bool>()) << e.state().dump();
    r = e.revision();
    e.click("marker.width_mm");
    e.key("a", {"Control_L"});
    e.type("5");
    e.key("Return");
    e.waitForEdit(r);
    keepScreenshot(e.screenshot(), "instrument");
    e.key("s", {"Control_L"});
    e.waitForState("dirty", false);
    e.key("q", {"Control_L"});
    const auto result = e.finish();
    ASSERT_EQ(result.exit_code, 0) << result.output;
  }
  const Lesson l = readLesson(dir / "lesson");
  ASSERT_EQ(l.instruments.size(), 1u);
  EXPECT_EQ(l.instruments[0].id, "left");
  ASSERT_TRUE(l.instruments[0].detector);
  const auto& m = std::get<MarkerDetectorSettings>(*l.instruments[0].detector);
  EXPECT_EQ(m.width_mm, 5);
  ASSERT_TRUE(m.tip_offset_widths);
  EXPECT_GT(*m.tip_offset_widths, 0.5);  // the jaws lie beyond the band
  cv::Mat frame = test::tissue({640, 360}, 40);
  test::drawTool(frame, tool);
  const auto found = ColourMarkerDetector(markerParamsOf(l)).detect(frame);
  ASSERT_FALSE(found.empty());
  EXPECT_EQ(found[0].label, "left");
  EXPECT_LT(cv::norm(found[0].tip_px - tool.tip), 2.0) << found[0].tip_px << " vs " << tool.tip;
}

}  // namespace
}  // namespace lapar
