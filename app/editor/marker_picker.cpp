#include "app/editor/marker_picker.h"

#include <chrono>
#include <deque>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "app/session/loop/pipeline.h"
#include "lesson/draw/draw_list.h"
#include "media/error.h"
#include "media/frame_source.h"
#include "render/compositor/compositor.h"
#include "render/gl/glfw_window.h"

// clang-format off
#include <epoxy/gl.h>
#include <GLFW/glfw3.h>
// clang-format on

namespace lapar {
namespace {

constexpr size_t kKeptFrames = 64;  // how far back Left can go
constexpr double kClickPx = 3;      // a press and release this close is a click, not a drag
constexpr auto kIdle = std::chrono::milliseconds(15);

const Color kBandColour{1.0f, 0.85f, 0.1f, 1.0f}, kFoundColour{0.2f, 1.0f, 0.3f, 1.0f},
    kTipColour{0.2f, 0.9f, 1.0f, 1.0f};

PolylineItem box(const cv::Rect2d& r, const Color& colour, float dash) {
  const cv::Point2f a(r.x, r.y), b(r.x + r.width, r.y + r.height);
  return {.points = {a, {b.x, a.y}, b, {a.x, b.y}},
          .closed = true,
          .color = colour,
          .width_px = 2,
          .dash_px = dash,
          .gap_px = dash};
}

void cross(DrawList& list, const cv::Point2d& p, float size, const Color& colour) {
  const cv::Point2f c(p.x, p.y);
  list.items.push_back(PolylineItem{.points = {c - cv::Point2f(size, 0), c + cv::Point2f(size, 0)},
                                    .color = colour,
                                    .width_px = 2});
  list.items.push_back(PolylineItem{.points = {c - cv::Point2f(0, size), c + cv::Point2f(0, size)},
                                    .color = colour,
                                    .width_px = 2});
}

// `text` broken into lines of at most `columns` characters, at spaces.
std::string wrapWords(const std::string& text, size_t columns) {
  std::string out, line;
  std::istringstream words(text);
  for (std::string word; words >> word;) {
    if (!line.empty() && line.size() + 1 + word.size() > columns) {
      out += line + "\n";
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
  }
  return out + line;
}

class Picker {
 public:
  Picker(FrameSource& source, const std::string& tool, const PickCheck& check,
         const PickerOptions& options)
      : source_(source), tool_(tool), check_(check), options_(options) {}

  std::optional<MarkerPick> run(int64_t first_frame) {
    while (frames_.empty() || frames_.back().index < first_frame)
      if (!readNext())
        throw Error("the video has no frame " + std::to_string(first_frame) + " (--frame)");
    current_ = frames_.size() - 1;
    openWindow();
    recheck();
    while (!window_->shouldClose() && !done_) {
      for (const WindowEvent& e : window_->pollEvents()) handle(e);
      draw();
      writeUiMap();
      std::this_thread::sleep_for(kIdle);
    }
    if (!accepted_) return std::nullopt;
    return pick();
  }

 private:
  bool readNext() {
    auto f = source_.read();
    if (!f) return false;
    frames_.push_back(Frame{f->pts_us, f->index, f->image.clone(), {}});
    if (frames_.size() > kKeptFrames) {
      frames_.pop_front();
      if (current_ > 0) --current_;
    }
    return true;
  }
  const Frame& frame() const { return frames_[current_]; }
  MarkerPick pick() const { return {frame().index, frame().image, band_, tip_}; }

  void openWindow() {
    const cv::Size size = frame().image.size();
    WindowOptions wo;
    wo.title = "lapar calibrate marker: " + tool_;
    // Small videos shown larger, to aim at their pixels; large ones fitted to a desktop.
    const double s = std::min({2.0, 1280.0 / size.width, 720.0 / size.height});
    wo.width = static_cast<int>(size.width * s);
    wo.height = static_cast<int>(size.height * s);
    wo.vsync = false;
    wo.resizable = false;
    try {
      window_ = GlfwWindow::open(wo);
    } catch (const Error& e) {
      throw Error(std::string(e.what()) +
                  " (the window needs a display; --band X,Y,W,H and --tip X,Y calibrate "
                  "without one)");
    }
    CompositorOptions co;
    co.width = size.width & ~1;
    co.height = size.height & ~1;
    compositor_ = std::make_unique<Compositor>(co);
  }

  // Window coordinates (the cursor's) -> frame pixels: window -> framebuffer -> composite ->
  // frame, each step the fit the compositor draws with.
  cv::Point2d toFrame(const cv::Point2d& cursor) const {
    const Presentation p = presentation();
    const cv::Point2d fb(cursor.x * p.framebuffer_per_window.width,
                         cursor.y * p.framebuffer_per_window.height);
    const auto unfit = [](const FrameFit& f, const cv::Point2d& out) {
      return cv::Point2d((out.x + 0.5 - f.offset.x) / f.scale - 0.5,
                         (out.y + 0.5 - f.offset.y) / f.scale - 0.5);
    };
    return unfit(compositor_->fit(), unfit(p.composite_in_framebuffer, fb));
  }
  // Frame pixels -> window coordinates (toFrame's inverse), for the map.
  cv::Point2d toWindow(const cv::Point2d& frame_px) const {
    const Presentation p = presentation();
    const cv::Point2f c = compositor_->fit().toOutput(cv::Point2f(frame_px.x, frame_px.y));
    const cv::Point2f fb = p.composite_in_framebuffer.toOutput(c);
    return {fb.x / p.framebuffer_per_window.width, fb.y / p.framebuffer_per_window.height};
  }
  // How the composite is shown: its fit into the framebuffer (Compositor::present), and the
  // framebuffer's pixels per window coordinate (HiDPI).
  struct Presentation {
    FrameFit composite_in_framebuffer;
    cv::Size2d framebuffer_per_window;
  };
  Presentation presentation() const {
    int ww = 0, wh = 0, fw = 0, fh = 0;
    glfwGetWindowSize(window_->handle(), &ww, &wh);
    window_->framebufferSize(&fw, &fh);
    return {fitFrame(compositor_->outputSize(), {fw, fh}),
            {static_cast<double>(std::max(fw, 1)) / std::max(ww, 1),
             static_cast<double>(std::max(fh, 1)) / std::max(wh, 1)}};
  }

  void handle(const WindowEvent& e) {
    using T = WindowEvent::Type;
    if (e.type == T::kMouseMove) {
      cursor_ = toFrame({e.x, e.y});
      if (dragging_) band_ = draftRect();
    } else if (e.type == T::kMouseButton && e.key == GLFW_MOUSE_BUTTON_LEFT) {
      if (e.action == GLFW_PRESS) {
        dragging_ = true;
        press_ = cursor_;
      } else if (e.action == GLFW_RELEASE && dragging_) {
        dragging_ = false;
        if (cv::norm(cursor_ - press_) < kClickPx)
          tip_ = cursor_;
        else
          band_ = draftRect();
        recheck();
      }
    } else if (e.type == T::kKey && e.action != GLFW_RELEASE) {
      key(e.key);
    } else if (e.type == T::kClose) {
      done_ = true;
    }
  }

  void key(int k) {
    if (k == GLFW_KEY_ESCAPE) done_ = true;
    if ((k == GLFW_KEY_ENTER || k == GLFW_KEY_KP_ENTER) && result_.ok) done_ = accepted_ = true;
    if (k == GLFW_KEY_RIGHT && (current_ + 1 < frames_.size() || readNext())) {
      ++current_;
      recheck();
    }
    if (k == GLFW_KEY_LEFT && current_ > 0) {
      --current_;
      recheck();
    }
  }

  cv::Rect draftRect() const {
    const cv::Rect r(cv::Point(cvRound(press_.x), cvRound(press_.y)),
                     cv::Point(cvRound(cursor_.x), cvRound(cursor_.y)));
    return r & cv::Rect(0, 0, frame().image.cols, frame().image.rows);
  }

  void recheck() {
    if (band_.area() <= 0) {
      result_ = {.message = "drag a rectangle inside " + tool_ + "'s colour band"};
      return;
    }
    result_ = check_(pick());
  }

  DrawList overlay() const {
    DrawList list;
    const float unit = std::max(12.0f, frame().image.rows / 40.0f);
    if (result_.ok) {
      list.items.push_back(box(result_.band_found, kFoundColour, 0));
      if (result_.tip_found) cross(list, *result_.tip_found, unit * 0.8f, kFoundColour);
    }
    if (band_.area() > 0) list.items.push_back(box(band_, kBandColour, unit * 0.3f));
    if (tip_) cross(list, *tip_, unit * 0.5f, kTipColour);
    const std::string keys = result_.ok ? "Enter saves, Esc cancels" : "Esc cancels";
    const size_t columns = static_cast<size_t>(frame().image.cols / (unit * 0.55f));
    list.items.push_back(TextItem{
        .utf8 =
            wrapWords(tool_ + ", frame " + std::to_string(frame().index) + ": " + result_.message,
                      columns) +
            "\n" +
            wrapWords("drag: the band; click: the tip; Left / Right: frames; " + keys, columns),
        .position = {unit * 0.5f, unit * 0.5f},
        .size_px = unit,
        .color = result_.ok ? Color{1, 1, 1, 1} : Color{1, 0.75f, 0.7f, 1},
        .background = {0, 0, 0, 0.6f},
        .padding_px = unit * 0.3f});
    return list;
  }

  void draw() {
    compositor_->beginFrame(frame());
    compositor_->draw(overlay());
    showInWindow(*compositor_, *window_);
  }

  // What a scripted test needs to aim its clicks and to wait for the window: where the frame
  // lies in the window and the pick's state. Written when it changes, by rename.
  void writeUiMap() {
    if (options_.ui_map.empty()) return;
    const cv::Point2d origin = toWindow({-0.5, -0.5}), one = toWindow({0.5, 0.5});
    nlohmann::json j;
    j["view"] = {{"x", origin.x}, {"y", origin.y}, {"scale", one.x - origin.x}};
    j["state"] = {{"frame", frame().index},
                  {"band", {band_.x, band_.y, band_.width, band_.height}},
                  {"tip", tip_ ? nlohmann::json{tip_->x, tip_->y} : nlohmann::json()},
                  {"ok", result_.ok},
                  {"message", result_.message}};
    const std::string text = j.dump();
    if (text == last_map_) return;
    last_map_ = text;
    const auto temp = options_.ui_map.string() + ".tmp";
    std::ofstream(temp) << text;
    std::filesystem::rename(temp, options_.ui_map);
  }
  FrameSource& source_;
  std::string tool_;
  const PickCheck& check_;
  PickerOptions options_;
  std::deque<Frame> frames_;
  size_t current_ = 0;
  std::unique_ptr<GlfwWindow> window_;
  std::unique_ptr<Compositor> compositor_;
  cv::Point2d cursor_, press_;
  bool dragging_ = false, done_ = false, accepted_ = false;
  cv::Rect band_;
  std::optional<cv::Point2d> tip_;
  PickCheckResult result_;
  std::string last_map_;
};

}  // namespace

std::optional<MarkerPick> pickMarker(FrameSource& source, int64_t first_frame,
                                     const std::string& tool, const PickCheck& check,
                                     const PickerOptions& options) {
  return Picker(source, tool, check, options).run(first_frame);
}

}  // namespace lapar
