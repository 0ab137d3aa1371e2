#pragma once
// The threads of an export pipeline: a decode thread filling a bounded queue from a
// FrameSource, and an encode thread draining one into a FrameSink. The GL thread in between is
// the caller's. Export never drops: both queues block when full. Errors on a worker thread are
// kept and rethrown on the caller's thread by finish().

#include <atomic>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "app/session/loop/stage_profiler.h"
#include "media/bounded_queue.h"
#include "media/frame_source.h"

namespace lapar {

class Compositor;
class GlfwWindow;

// Shows the frame just composed in the window (composes the RGBA view, letterboxed to the
// window's framebuffer) and swaps its buffers.
void showInWindow(Compositor& compositor, GlfwWindow& window);

// Prints decodeWarning's line for a source read as far as it could be (nothing when clean).
void warnAboutDecoding(const std::string& input, const DecodeStats& stats);

// Set by SIGINT / SIGTERM (see installInterruptHandler): pipelines stop reading and finish the
// output cleanly with the frames so far.
extern std::atomic<bool> g_interrupted;
// First Ctrl-C asks for a clean stop; a second one ends the process at once.
void installInterruptHandler();

class DecodeThread {
 public:
  // Reads frames [first, first + max_frames) (max_frames < 0: to the end) into a queue.
  DecodeThread(FrameSource& source, StageProfiler* profiler, int64_t max_frames = -1,
               size_t queue_size = 3);
  ~DecodeThread();
  // The next frame, or nullopt at the end (or after an interrupt or error).
  std::optional<Frame> next() { return queue_.pop(); }
  // Stops early (the consumer has had enough); safe to call twice.
  void stop();
  // Stops, joins and rethrows a decode error, if any.
  void finish();

 private:
  void run();
  FrameSource& source_;
  StageProfiler* profiler_;
  int64_t max_frames_;
  BoundedQueue<Frame> queue_;
  std::exception_ptr error_;
  std::thread thread_;
};

class EncodeThread {
 public:
  EncodeThread(FrameSink& sink, StageProfiler* profiler, size_t queue_size = 3);
  ~EncodeThread();
  // Queues a frame (waits while the queue is full). Rethrows an encoder error early.
  void push(Frame frame);
  // Flushes: closes the queue, joins, closes the sink; rethrows an encode error.
  void finish();
  int64_t framesWritten() const { return written_.load(); }

 private:
  void run();
  FrameSink& sink_;
  StageProfiler* profiler_;
  BoundedQueue<Frame> queue_;
  std::atomic<int64_t> written_{0};
  std::atomic<bool> failed_{false};
  std::exception_ptr error_;
  std::thread thread_;
  bool finished_ = false;
};

}  // namespace lapar
