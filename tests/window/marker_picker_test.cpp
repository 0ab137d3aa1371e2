// `lapar calibrate marker` without --band, under an X server (Xvfb in CI), driven by synthetic
// input (XTest): a rectangle dragged on the green band and a click on the tip make a marker
// file that finds the band and the tip as the command-line calibration does; a rectangle on
// tissue is refused in the window (Enter does nothing); Right steps to the next frame; Esc
// cancels and writes nothing. The picker's --ui-map says where the frame lies in the window and
// what it has picked, so the clicks aim at frame pixels and the test waits for the window.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <thread>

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

const cv::Size kSize(384, 288);

test::DrawnTool leftTool(int i) {
  return test::bandedTool({140.0 + 4 * i, 130.0 + 2 * i}, {-300, 40}, {60, 190, 50});
}

void writeVideo(const fs::path& path) {
  auto writer = VideoWriter::open(path, {.width = kSize.width,
                                         .height = kSize.height,
                                         .codec = VideoCodec::kFfv1,
                                         .lossless_rgb = true});
  for (int i = 0; i < 3; ++i) {
    cv::Mat frame = test::tissue(kSize, 40 + i);
    test::drawTool(frame, leftTool(i));
    writer->write(Frame{i * 1000000LL / 30, i, frame, {}});
  }
  writer->close();
}

// One picker process and the synthetic input aimed at it.
class Picker {
 public:
  Picker(const fs::path& dir, const fs::path& out) : map_(dir / "ui_map.json") {
    fs::remove(map_.path());
    const std::vector<std::string> argv = {test::laparBinary().string(),
                                           "calibrate",
                                           "marker",
                                           "--input",
                                           (dir / "bands.mkv").string(),
                                           "--tool",
                                           "left",
                                           "--output",
                                           out.string(),
                                           "--ui-map",
                                           map_.path().string()};
    thread_ = std::thread([this, argv] {
      result_ = test::runCommand(argv, 120);
      done_ = true;
    });
    waitFor([](const Json&) { return true; }, "the picker's first frame");
    x_.moveTo(5, 5);  // no window manager: focus follows the pointer, the window is at 0,0
    x_.flush();
    std::this_thread::sleep_for(300ms);
  }
  ~Picker() {
    if (thread_.joinable()) thread_.join();
  }
  Json map() const { return map_.read(); }
  void waitFor(const std::function<bool(const Json&)>& ready, const std::string& what) {
    if (map_.waitFor(ready, done_)) return;
    ADD_FAILURE() << "timed out waiting for " << what << "\n"
                  << map().dump() << "\n"
                  << result_.output;
  }
  void move(const cv::Point2d& frame_px) {
    const cv::Point2d w = map_.onView(frame_px.x, frame_px.y);
    x_.moveTo(static_cast<int>(std::lround(w.x)), static_cast<int>(std::lround(w.y)));
    x_.flush();
    std::this_thread::sleep_for(80ms);
  }
  void button(bool press) {
    x_.button(1, press);
    x_.flush();
    std::this_thread::sleep_for(80ms);
  }
  void drag(const cv::Point2d& from, const cv::Point2d& to) {
    move(from);
    button(true);
    move((from + to) / 2);
    move(to);
    button(false);
  }
  void click(const cv::Point2d& p) {
    move(p);
    button(true);
    button(false);
  }
  void key(const std::string& keysym) {
    const int code = x_.keycode(keysym);
    x_.key(code, true);
    x_.key(code, false);
    x_.flush();
    std::this_thread::sleep_for(150ms);
  }
  const test::CommandResult& join() {
    thread_.join();
    return result_;
  }

 private:
  test::UiMap map_;
  test::XInput x_;
  test::CommandResult result_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

class MarkerPickerWindow : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no X display (./run test provides Xvfb)";
    dir_ = test::scratchDir(
        "MarkerPicker." +
        std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    writeVideo(dir_ / "bands.mkv");
  }
  fs::path dir_;
};

TEST_F(MarkerPickerWindow, ADraggedBandAndAClickedTipMakeTheFile) {
  const fs::path out = dir_ / "markers.yml";
  test::DisplayLock lock;
  {
    Picker picker(dir_, out);
    // Tissue first: refused in the window, and Enter does not accept it.
    picker.drag({30, 240}, {42, 252});
    // Until the whole rectangle is checked (while the button is down, the map shows the drag).
    picker.waitFor(
        [](const Json& m) {
          return m["state"]["band"][2] == 12 &&
                 m["state"]["message"].get<std::string>().find("30,240,12,12") != std::string::npos;
        },
        "the tissue rectangle checked");
    EXPECT_FALSE(picker.map()["state"]["ok"].get<bool>());
    EXPECT_NE(picker.map()["state"]["message"].get<std::string>().find("not the band's colour"),
              std::string::npos)
        << picker.map().dump();
    picker.key("Return");
    EXPECT_FALSE(fs::exists(out));
    // Next frame, then the band and the tip there.
    picker.key("Right");
    picker.waitFor([](const Json& m) { return m["state"]["frame"] == 1; }, "frame 1");
    const cv::Point2d c = test::bandCentre(leftTool(1));
    picker.drag(c - cv::Point2d(4, 3), c + cv::Point2d(4, 3));
    picker.click(leftTool(1).tip);
    picker.waitFor(
        [](const Json& m) { return m["state"]["ok"] == true && !m["state"]["tip"].is_null(); },
        "an accepted band and tip");
    picker.key("Return");
    const auto& r = picker.join();
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("wrote " + out.string() + " (left)"), std::string::npos) << r.output;
  }
  // As the command line's calibration: the band found, and the tip within a pixel of the click.
  const MarkerDetectorParams params = readMarkerFile(out);
  ASSERT_EQ(params.markers.size(), 1u);
  EXPECT_GT(params.markers[0].tip_offset_widths, 0.5);
  cv::Mat frame = test::tissue(kSize, 42);
  test::drawTool(frame, leftTool(2));
  const auto found = ColourMarkerDetector(params).detect(frame);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_LT(cv::norm(found[0].tip_px - leftTool(2).tip), 2.0)
      << found[0].tip_px.x << "," << found[0].tip_px.y;
}

TEST_F(MarkerPickerWindow, EscapeCancelsAndWritesNothing) {
  const fs::path out = dir_ / "markers.yml";
  test::DisplayLock lock;
  Picker picker(dir_, out);
  const cv::Point2d c = test::bandCentre(leftTool(0));
  picker.drag(c - cv::Point2d(4, 3), c + cv::Point2d(4, 3));
  picker.waitFor([](const Json& m) { return m["state"]["ok"] == true; }, "an accepted band");
  picker.key("Escape");
  const auto& r = picker.join();
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("cancelled in the window: nothing was written"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace lapar
