// `lapar play`: a lesson live in a window, over a video played in real time or a camera. The
// trainee's keys drive the lesson (next / previous step, pause, HUD, re-acquire, and the
// lesson's own key triggers); Esc or closing the window ends it.
// Threads: capture (newest frame kept: one in flight, one queued; stale ones dropped) -> GL on
// the main thread -> encode (recordings, fragmented MP4 so a crash leaves a playable file).
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <thread>

#include "app/commands.h"
#include "app/lesson_session.h"
#include "app/pipeline.h"
#include "media/bounded_queue.h"
#include "media/error.h"
#include "media/frame_source.h"
#include "media/video_writer.h"
#include "render/compositor.h"
#include "render/glfw_window.h"
#include "render/i420_readback.h"

#include <epoxy/gl.h>
#include <GLFW/glfw3.h>

namespace lapar {
namespace {

struct PlayArgs {
  std::string lesson, input, camera, record, record_raw;
};

// Frames as they come, newest first: a file is paced by its timestamps (real time), a camera by
// itself; whatever the GL thread has not taken when a newer frame arrives is dropped.
class LiveFrames {
 public:
  explicit LiveFrames(FrameSource& source) : source_(source), queue_(1) {
    thread_ = std::thread([this] { run(); });
  }
  ~LiveFrames() {
    queue_.close();
    thread_.join();
  }
  std::optional<Frame> next() { return queue_.pop(); }
  int64_t dropped() const { return dropped_.load(); }
  void rethrow() const {
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void run() {
    try {
      const bool pace = !source_.live();
      const auto start = std::chrono::steady_clock::now();
      std::optional<int64_t> first_us;
      while (!queue_.closed() && !g_interrupted.load()) {
        std::optional<Frame> frame = source_.read();
        if (!frame) break;
        if (!first_us) first_us = frame->pts_us;
        if (pace)
          std::this_thread::sleep_until(start +
                                        std::chrono::microseconds(frame->pts_us - *first_us));
        dropped_ += static_cast<int64_t>(queue_.pushDroppingOldest(std::move(*frame)));
      }
    } catch (...) {
      error_ = std::current_exception();
    }
    queue_.close();
  }

  FrameSource& source_;
  BoundedQueue<Frame> queue_;
  std::atomic<int64_t> dropped_{0};
  std::exception_ptr error_;
  std::thread thread_;
};

// GLFW key -> the lesson's key name ("" for keys lessons do not name).
std::string lessonKeyName(int key) {
  if (key >= GLFW_KEY_A && key <= GLFW_KEY_Z)
    return std::string(1, static_cast<char>('a' + key - GLFW_KEY_A));
  if (key >= GLFW_KEY_0 && key <= GLFW_KEY_9)
    return std::string(1, static_cast<char>('0' + key - GLFW_KEY_0));
  if (key >= GLFW_KEY_F1 && key <= GLFW_KEY_F12)
    return "f" + std::to_string(key - GLFW_KEY_F1 + 1);
  switch (key) {
    case GLFW_KEY_SPACE: return "space";
    case GLFW_KEY_ENTER: return "enter";
    case GLFW_KEY_TAB: return "tab";
    case GLFW_KEY_BACKSPACE: return "backspace";
    case GLFW_KEY_LEFT: return "left";
    case GLFW_KEY_RIGHT: return "right";
    case GLFW_KEY_UP: return "up";
    case GLFW_KEY_DOWN: return "down";
    case GLFW_KEY_PAGE_UP: return "page_up";
    case GLFW_KEY_PAGE_DOWN: return "page_down";
    case GLFW_KEY_HOME: return "home";
    case GLFW_KEY_END: return "end";
    default: return "";
  }
}

// The keys pressed since the last frame; Esc or a close request sets `quit`.
std::vector<std::string> pollKeys(GlfwWindow& window, bool& quit) {
  std::vector<std::string> keys;
  for (const WindowEvent& e : window.pollEvents()) {
    if (e.type == WindowEvent::Type::kClose) quit = true;
    if (e.type != WindowEvent::Type::kKey || e.action != GLFW_PRESS) continue;
    if (e.key == GLFW_KEY_ESCAPE) quit = true;
    const std::string name = lessonKeyName(e.key);
    if (!name.empty()) keys.push_back(name);
  }
  return keys;
}

std::unique_ptr<VideoWriter> openRecording(const std::string& path, const StreamInfo& in,
                                           cv::Size size) {
  if (path.empty()) return nullptr;
  WriterOptions w;
  w.width = size.width;
  w.height = size.height;
  w.frame_rate = in.frame_rate.valid() ? in.frame_rate : Rational{30, 1};
  w.time_base = {1, 1'000'000};  // dropped frames leave gaps: keep the real times
  w.preset = "veryfast";
  w.fragmented = true;
  w.matrix = in.matrix;
  w.range = in.range;
  return VideoWriter::open(path, w);
}

// One recording fed on its own encode thread.
struct Recording {
  std::unique_ptr<VideoWriter> writer;
  std::unique_ptr<EncodeThread> encode;
  Recording(const std::string& path, const StreamInfo& in, cv::Size size)
      : writer(openRecording(path, in, size)),
        encode(writer ? std::make_unique<EncodeThread>(*writer, nullptr) : nullptr) {}
  void push(Frame frame) {
    if (encode) encode->push(std::move(frame));
  }
  void finish() {
    if (encode) encode->finish();
  }
};

std::unique_ptr<FrameSource> openInput(const PlayArgs& args) {
  if (args.input.empty() == args.camera.empty())
    throw UsageError("play: give exactly one of --input VIDEO and --camera /dev/videoN");
  SourceOptions options;
  options.want_image = true;  // the instruments are tracked on BGR
  options.want_yuv = true;
  return openFrameSource(args.input.empty() ? args.camera : args.input, options);
}

std::unique_ptr<GlfwWindow> openWindow(const PlayArgs& args, cv::Size size) {
  WindowOptions wo;
  wo.title = "lapar play: " + args.lesson;
  wo.width = std::min(size.width, 1280);
  wo.height = wo.width * size.height / size.width;
  wo.vsync = false;  // the video's clock paces the loop
  return GlfwWindow::open(wo);
}

int runPlay(const PlayArgs& args) {
  installInterruptHandler();
  auto source = openInput(args);
  const StreamInfo& in = source->info();
  const cv::Size size(in.width & ~1, in.height & ~1);
  LessonSession session(args.lesson, {in.width, in.height},
                        args.record.empty() ? LessonOutputs{} : lessonOutputsBeside(args.record));
  auto window = openWindow(args, size);
  CompositorOptions co;
  co.width = size.width;
  co.height = size.height;
  co.output_matrix = in.matrix;
  co.output_range = in.range;
  co.rgba_output = true;
  Compositor compositor(co);
  I420Readback readback(size, in.matrix, in.range);
  Recording composed(args.record, in, size), raw(args.record_raw, in, size);
  LiveFrames frames(*source);
  int64_t count = 0, first_pts = -1;
  bool quit = false;
  while (auto frame = frames.next()) {
    if (first_pts < 0) first_pts = frame->pts_us;
    frame->pts_us -= first_pts;
    frame->index = count++;
    raw.push(*frame);
    const DrawList list = session.frame(*frame, pollKeys(*window, quit));
    compositor.beginFrame(*frame);
    compositor.uploadBackground();
    compositor.draw(list);
    if (composed.encode) {
      compositor.composeI420();
      if (auto done = readback.push(compositor, frame->pts_us, frame->index))
        composed.push(std::move(*done));
    }
    showInWindow(compositor, *window);
    if (quit || g_interrupted.load()) break;
  }
  if (composed.encode)
    while (auto done = readback.drain()) composed.push(std::move(*done));
  frames.rethrow();
  composed.finish();
  raw.finish();
  session.writeOutputs();
  std::fprintf(stderr, "played %lld frames (%lld stale frames dropped)%s%s\n",
               static_cast<long long>(count), static_cast<long long>(frames.dropped()),
               args.record.empty() ? "" : ", recorded to ", args.record.c_str());
  return g_interrupted.load() ? 130 : 0;
}

}  // namespace

CommandRunner addPlayCommand(CLI::App& app) {
  auto args = std::make_shared<PlayArgs>();
  CLI::App* cmd = app.add_subcommand("play", "Play a lesson live in a window");
  cmd->add_option("--lesson", args->lesson, "The lesson folder (lesson.json)")->required();
  cmd->add_option("--input,-i", args->input, "A video, played in real time");
  cmd->add_option("--camera", args->camera, "A V4L2 camera, e.g. /dev/video0");
  cmd->add_option("--record", args->record,
                  "Record the composed view (fragmented MP4: a crash leaves a playable file); "
                  "the tips CSV, metrics JSON and report go beside it");
  cmd->add_option("--record-raw", args->record_raw, "Also record the camera's own view");
  return [args] { return runPlay(*args); };
}

}  // namespace lapar
