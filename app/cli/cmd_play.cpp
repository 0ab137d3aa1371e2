// `lapar play`: a lesson live in a window, over a video played in real time or a camera. The
// trainee's keys drive the lesson (next / previous step, pause, HUD, re-acquire, and the
// lesson's own key triggers); Esc or closing the window ends it.
// Threads: capture (newest frame kept: one in flight, one queued; stale ones dropped) -> GL on
// the main thread -> encode (recordings, fragmented MP4 so a crash leaves a playable file).
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <thread>

#include "app/cli/commands.h"
#include "app/session/lesson_session.h"
#include "app/session/loop/frame_loop.h"
#include "app/session/loop/live_frames.h"
#include "app/session/loop/pipeline.h"
#include "app/session/loop/window_keys.h"
#include "media/error.h"
#include "media/ffmpeg/video_writer.h"
#include "media/frame_source.h"
#include "media/stereo_source.h"
#include "render/gl/glfw_window.h"

namespace lapar {
namespace {

struct PlayArgs {
  std::string lesson, input, camera, record, record_raw;
  LessonDepth depth;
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

// The raw recording (the camera's frames as they came), fed on its own encode thread.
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

// Plays the lesson until the input ends or the trainee quits. While the lesson is paused over
// a file, the file waits too and the last frame is shown again (the lesson still sees keys and
// its fades go on); a camera goes on and only the lesson's clock stops.
class PlayScene : public FrameFeed, public FrameScene {
 public:
  PlayScene(LessonSession& session, LiveFrames& frames, Recording& raw, Rational frame_rate,
            bool side_by_side)
      : session_(session),
        frames_(frames),
        raw_(raw),
        side_by_side_(side_by_side),
        hold_interval_(frame_rate.valid() ? std::chrono::microseconds(
                                                static_cast<int64_t>(1e6 / frame_rate.toDouble()))
                                          : std::chrono::microseconds(33'333)) {}

  std::optional<Frame> next() override {
    repeat_ = held_ && session_.step().paused && frames_.pausable();
    if (repeat_) return heldAgain();
    while (auto frame = frames_.next()) {
      if (first_pts_ < 0) first_pts_ = frame->pts_us;
      frame->pts_us -= first_pts_;
      if (!held_ || frame->pts_us > held_->pts_us) return frame;  // else read before the pause
    }
    return std::nullopt;
  }

  ShownFrame prepare(Frame& frame, const WindowInput& input) override {
    ShownFrame out;
    out.last = input.quit;
    if (repeat_) {
      out.frame = &frame;
      out.list = session_.hold(frame.pts_us, input.keys);
      held_->pts_us = frame.pts_us;
    } else {
      raw_.push(frame);
      // A side-by-side stereo input shows its left view; the right one only measures.
      std::optional<StereoFrame> views;
      if (side_by_side_) views = splitSideBySide(frame);
      Frame& shown = side_by_side_ ? views->left : frame;
      out.list = session_.frame(shown, input.keys, side_by_side_ ? &views->right : nullptr);
      held_ = std::move(shown);
      paused_since_ = Clock::now();
      held_pts_ = held_->pts_us;
      out.frame = &*held_;
    }
    frames_.setPaused(session_.step().paused);
    return out;
  }

 private:
  using Clock = std::chrono::steady_clock;

  // The frame shown last, once more, on the session's clock.
  Frame heldAgain() {
    std::this_thread::sleep_for(hold_interval_);
    Frame again = *held_;
    again.pts_us = held_pts_ + std::chrono::duration_cast<std::chrono::microseconds>(
                                   Clock::now() - paused_since_).count();
    return again;
  }

  LessonSession& session_;
  LiveFrames& frames_;
  Recording& raw_;
  const bool side_by_side_;
  const Clock::duration hold_interval_;
  std::optional<Frame> held_;  // the frame shown last
  int64_t held_pts_ = 0;       // its own pts
  Clock::time_point paused_since_;
  int64_t first_pts_ = -1;
  bool repeat_ = false;  // next() returned the held frame again
};

CompositorOptions playCompositor(const StreamInfo& in, cv::Size size) {
  CompositorOptions co;
  co.width = size.width;
  co.height = size.height;
  co.output_matrix = in.matrix;
  co.output_range = in.range;
  co.rgba_output = true;
  co.blend_on_cpu = true;  // the recording's blend: the window shows the GL composite
  return co;
}

int runPlay(const PlayArgs& args) {
  installInterruptHandler();
  auto source = openInput(args);
  const StreamInfo in = shownView(source->info(), !args.depth.stereo.empty());
  const cv::Size size(in.width & ~1, in.height & ~1);
  LessonSession session(args.lesson, {in.width, in.height},
                        args.record.empty() ? LessonOutputs{} : lessonOutputsBeside(args.record),
                        TrackerMethod::kLapar, args.depth);
  auto window = openWindow(args, size);
  const StreamInfo& camera = source->info();  // both views, with a side-by-side input
  auto composed = openRecording(args.record, in, size);
  Recording raw(args.record_raw, camera, {camera.width & ~1, camera.height & ~1});
  FrameLoop loop(playCompositor(in, size), {composed.get(), window.get(), nullptr});
  LiveFrames frames(*source);
  PlayScene scene(session, frames, raw, in.frame_rate, !args.depth.stereo.empty());
  const int64_t played = loop.run(scene, scene);
  loop.finish();
  frames.rethrow();
  raw.finish();
  session.writeOutputs();
  if (!args.input.empty()) warnAboutDecoding(args.input, source->stats());
  std::fprintf(stderr, "played %lld frames (%lld stale frames dropped)%s%s\n",
               static_cast<long long>(played), static_cast<long long>(frames.dropped()),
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
