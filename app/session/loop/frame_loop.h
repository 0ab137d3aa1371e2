#pragma once
// FrameLoop: the one frame loop of every front end (`render`, `play`, `synth`):
//
//   FrameFeed --Frame--> FrameScene::prepare (track, decide the DrawList) --> FrameScene::paint
//   (the compositor) --> I420 readback --> encode thread, and / or the window
//
// A front end configures it with where frames come from (a decode thread, live frames, a
// generated scene), what goes over each frame, and where the result goes (an encoder, a
// window, both). The loop runs on the GL thread: the caller makes the GL context (a window or
// a headless one) before constructing it.

#include <cstdint>
#include <memory>
#include <optional>

#include "app/session/loop/pipeline.h"
#include "app/session/loop/stage_profiler.h"
#include "app/session/loop/window_keys.h"
#include "lesson/draw/draw_list.h"
#include "media/frame.h"
#include "render/compositor/compositor.h"
#include "render/compositor/i420_readback.h"

namespace lapar {

class GlfwWindow;
class ProgressReporter;

// Where frames come from, in order, with pts counted from the first frame (0).
class FrameFeed {
 public:
  virtual ~FrameFeed() = default;
  // The next frame, or nullopt at the end.
  virtual std::optional<Frame> next() = 0;
};

// An export's frames: a decode thread that never drops, pts rebased to the first frame.
class DecodedFeed : public FrameFeed {
 public:
  explicit DecodedFeed(DecodeThread& decode) : decode_(decode) {}
  std::optional<Frame> next() override;

 private:
  DecodeThread& decode_;
  int64_t first_pts_ = -1;
};

// One frame as the loop shows it.
struct ShownFrame {
  const Frame* frame = nullptr;  // the picture shown (e.g. the left view of a stereo frame)
  DrawList list;                 // what is drawn over it
  bool last = false;             // shown, then the loop ends (the user quit)
};

// What a front end puts over each frame.
class FrameScene {
 public:
  virtual ~FrameScene() = default;
  // Decides what is shown for `frame` (its index is set); `input`: the window's keys and quit
  // since the previous frame (none off-screen).
  virtual ShownFrame prepare(Frame& frame, const WindowInput& input) = 0;
  // Draws it into the compositor. The default draws the frame as the background and the list
  // over it. Returns the picture composeI420 converts, or null for the compositor's own.
  virtual const gl::Texture* paint(Compositor& compositor, const ShownFrame& shown,
                                   StageProfiler* profiler);
};

struct FrameLoopOutputs {
  FrameSink* sink = nullptr;          // encoded on its own thread; null: not encoded
  GlfwWindow* window = nullptr;       // shown and polled for keys; null: off-screen
  StageProfiler* profiler = nullptr;  // stage times, with glFinish after each GL stage
};

class FrameLoop {
 public:
  FrameLoop(const CompositorOptions& options, const FrameLoopOutputs& outputs);
  ~FrameLoop();

  // Runs until the feed ends, the scene's last frame or an interrupt. Returns the frames shown.
  int64_t run(FrameFeed& feed, FrameScene& scene, ProgressReporter* progress = nullptr);
  // Drains the readback ring into the encoder and flushes it; rethrows an encoder error.
  void finish();

  Compositor& compositor() { return compositor_; }
  int64_t framesWritten() const { return encode_ ? encode_->framesWritten() : 0; }

 private:
  WindowInput pollWindow();
  // Sends what the compositor holds on: converted and read back for the encoder, shown.
  void emit(int64_t pts_us, int64_t index, const gl::Texture* picture);

  Compositor compositor_;
  std::optional<I420Readback> readback_;
  std::unique_ptr<EncodeThread> encode_;
  GlfwWindow* window_;
  StageProfiler* profiler_;
};

// glFinish while profiling, so that llvmpipe's deferred work counts in the stage that queued it.
void finishStage(const StageProfiler* profiler);

}  // namespace lapar
