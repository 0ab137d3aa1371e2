// `lapar play`: a lesson live in a window, over a video played in real time or a camera. The
// trainee's keys drive the lesson (next / previous step, pause, HUD, re-acquire, and the
// lesson's own key triggers); Esc or closing the window ends it.
// Threads: capture (newest frame kept: one in flight, one queued; stale ones dropped) -> GL on
// the main thread -> encode (recordings, fragmented MP4 so a crash leaves a playable file).
#include <CLI/CLI.hpp>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <thread>

#include "app/cli/commands.h"
#include "app/session/lesson_session.h"
#include "app/session/pipeline.h"
#include "app/session/window_keys.h"
#include "media/bounded_queue.h"
#include "media/error.h"
#include "media/ffmpeg/video_writer.h"
#include "media/frame_source.h"
#include "media/stereo_source.h"
#include "render/compositor/compositor.h"
#include "render/compositor/i420_readback.h"
#include "render/gl/glfw_window.h"

#include <epoxy/gl.h>
#include <GLFW/glfw3.h>

namespace lapar {
namespace {

struct PlayArgs {
  std::string lesson, input, camera, record, record_raw;
  LessonDepth depth;
};

// Frames as they come, newest first: a file is paced by its timestamps (real time), a camera by
// itself; whatever the GL thread has not taken when a newer frame arrives is dropped. A file
// can be paused: reading stops and the pacing resumes where it left off; its frames' pts then
// run on the session's clock (the video's time plus the time spent paused).
class LiveFrames {
 public:
  explicit LiveFrames(FrameSource& source) : source_(source), queue_(1) {
    thread_ = std::thread([this] { run(); });
  }
  ~LiveFrames() {
    queue_.close();
    setPaused(false);
    thread_.join();
  }
  std::optional<Frame> next() { return queue_.pop(); }
  bool pausable() const { return !source_.live(); }
  void setPaused(bool paused) {
    if (!pausable()) return;
    {
      std::lock_guard lock(mutex_);
      if (paused == paused_) return;
      paused_ = paused;
      if (paused)
        paused_at_ = Clock::now();
      else
        paused_total_ += Clock::now() - paused_at_;
    }
    resumed_.notify_all();
  }
  int64_t dropped() const { return dropped_.load(); }
  void rethrow() const {
    if (error_) std::rethrow_exception(error_);
  }

 private:
  using Clock = std::chrono::steady_clock;

  // Waits while paused; returns the time spent paused so far.
  Clock::duration waitWhilePaused() {
    std::unique_lock lock(mutex_);
    resumed_.wait(lock, [&] { return !paused_; });
    return paused_total_;
  }

  void run() {
    try {
      const bool pace = !source_.live();
      const auto start = Clock::now();
      std::optional<int64_t> first_us;
      while (!queue_.closed() && !g_interrupted.load()) {
        const Clock::duration paused = waitWhilePaused();
        std::optional<Frame> frame = source_.read();
        if (!frame) break;
        if (!first_us) first_us = frame->pts_us;
        if (pace) {
          std::this_thread::sleep_until(start + paused +
                                        std::chrono::microseconds(frame->pts_us - *first_us));
          frame->pts_us += std::chrono::duration_cast<std::chrono::microseconds>(paused).count();
        }
        dropped_ += static_cast<int64_t>(queue_.pushDroppingOldest(std::move(*frame)));
      }
    } catch (...) {
      error_ = std::current_exception();
    }
    queue_.close();
  }

  FrameSource& source_;
  BoundedQueue<Frame> queue_;
  std::mutex mutex_;
  std::condition_variable resumed_;
  bool paused_ = false;
  Clock::time_point paused_at_;
  Clock::duration paused_total_{};
  std::atomic<int64_t> dropped_{0};
  std::exception_ptr error_;
  std::thread thread_;
};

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
  options.want_image = false;  // the lesson tracks on images it makes from the planes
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

// The composed view of each frame: drawn, recorded (when asked) and shown.
struct View {
  Compositor& compositor;
  I420Readback& readback;
  Recording& composed;
  GlfwWindow& window;

  void show(const Frame& frame, const DrawList& list) {
    compositor.beginFrame(frame);
    compositor.uploadBackground();
    compositor.draw(list);
    if (composed.encode) {
      compositor.composeI420();
      if (auto done = readback.push(compositor, frame.pts_us, frame.index))
        composed.push(std::move(*done));
    }
    showInWindow(compositor, window);
  }
  void finish() {
    if (composed.encode)
      while (auto done = readback.drain()) composed.push(std::move(*done));
  }
};

// Plays the lesson until the input ends or the trainee quits. While the lesson is paused over
// a file, the file waits too and the last frame is shown again (the lesson still sees keys and
// its fades go on); a camera goes on and only the lesson's clock stops.
class PlayLoop {
 public:
  PlayLoop(LessonSession& session, LiveFrames& frames, View& view, Recording& raw,
           Rational frame_rate, bool side_by_side)
      : session_(session),
        frames_(frames),
        view_(view),
        raw_(raw),
        side_by_side_(side_by_side),
        hold_interval_(frame_rate.valid() ? std::chrono::microseconds(
                                                static_cast<int64_t>(1e6 / frame_rate.toDouble()))
                                          : std::chrono::microseconds(33'333)) {}

  void run() {
    while (!quit_ && !g_interrupted.load()) {
      if (held_ && session_.step().paused && frames_.pausable()) {
        holdFrame();
        continue;
      }
      auto frame = frames_.next();
      if (!frame) break;
      playFrame(std::move(*frame));
    }
  }
  int64_t frames() const { return count_; }

 private:
  using Clock = std::chrono::steady_clock;

  void playFrame(Frame frame) {
    if (first_pts_ < 0) first_pts_ = frame.pts_us;
    frame.pts_us -= first_pts_;
    if (held_ && frame.pts_us <= held_->pts_us) return;  // read before the pause: stale
    frame.index = count_++;
    raw_.push(frame);
    const WindowInput input = pollWindowInput(view_.window);
    quit_ = input.quit;
    // A side-by-side stereo input shows its left view; the right one only measures.
    std::optional<StereoFrame> views;
    if (side_by_side_) views = splitSideBySide(frame);
    Frame& shown = side_by_side_ ? views->left : frame;
    const DrawList list =
        session_.frame(shown, input.keys, side_by_side_ ? &views->right : nullptr);
    view_.show(shown, list);
    held_ = std::move(shown);
    paused_since_ = Clock::now();
    held_pts_ = held_->pts_us;
    frames_.setPaused(session_.step().paused);
  }

  void holdFrame() {
    std::this_thread::sleep_for(hold_interval_);
    const WindowInput input = pollWindowInput(view_.window);
    quit_ = input.quit;
    Frame again = *held_;
    again.pts_us = held_pts_ + std::chrono::duration_cast<std::chrono::microseconds>(
                                   Clock::now() - paused_since_).count();
    again.index = count_++;
    view_.show(again, session_.hold(again.pts_us, input.keys));
    held_->pts_us = again.pts_us;
    frames_.setPaused(session_.step().paused);
  }

  LessonSession& session_;
  LiveFrames& frames_;
  View& view_;
  Recording& raw_;
  const bool side_by_side_;
  const Clock::duration hold_interval_;
  std::optional<Frame> held_;  // the frame shown last
  int64_t held_pts_ = 0;       // its own pts
  Clock::time_point paused_since_;
  int64_t count_ = 0, first_pts_ = -1;
  bool quit_ = false;
};

int runPlay(const PlayArgs& args) {
  installInterruptHandler();
  auto source = openInput(args);
  const StreamInfo in = shownView(source->info(), !args.depth.stereo.empty());
  const cv::Size size(in.width & ~1, in.height & ~1);
  LessonSession session(args.lesson, {in.width, in.height},
                        args.record.empty() ? LessonOutputs{} : lessonOutputsBeside(args.record),
                        TrackerMethod::kLapar, args.depth);
  auto window = openWindow(args, size);
  CompositorOptions co;
  co.width = size.width;
  co.height = size.height;
  co.output_matrix = in.matrix;
  co.output_range = in.range;
  co.rgba_output = true;
  co.blend_on_cpu = true;  // the recording's blend: the window shows the GL composite
  Compositor compositor(co);
  I420Readback readback(size, in.matrix, in.range);
  const StreamInfo& camera = source->info();  // both views, with a side-by-side input
  Recording composed(args.record, in, size),
      raw(args.record_raw, camera, {camera.width & ~1, camera.height & ~1});
  View view{compositor, readback, composed, *window};
  LiveFrames frames(*source);
  PlayLoop loop(session, frames, view, raw, in.frame_rate, !args.depth.stereo.empty());
  loop.run();
  view.finish();
  frames.rethrow();
  composed.finish();
  raw.finish();
  session.writeOutputs();
  std::fprintf(stderr, "played %lld frames (%lld stale frames dropped)%s%s\n",
               static_cast<long long>(loop.frames()), static_cast<long long>(frames.dropped()),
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
  addLessonDepthOptions(cmd, args->depth);
  return [args] { return runPlay(*args); };
}

}  // namespace lapar
