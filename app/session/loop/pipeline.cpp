#include "app/session/loop/pipeline.h"

#include <csignal>
#include <cstdio>

#include "media/error.h"
#include "render/compositor/compositor.h"
#include "render/gl/glfw_window.h"

namespace lapar {

void showInWindow(Compositor& compositor, GlfwWindow& window) {
  compositor.composeRgba();
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  int w = 0, h = 0;
  window.framebufferSize(&w, &h);
  compositor.present(w, h);
  window.swapBuffers();
}

void warnAboutDecoding(const std::string& input, const DecodeStats& stats) {
  const std::string warning = decodeWarning(input, stats);
  if (!warning.empty()) std::fprintf(stderr, "%s\n", warning.c_str());
}

std::atomic<bool> g_interrupted{false};

namespace {
void onInterrupt(int signal) {
  g_interrupted.store(true);
  std::signal(signal, SIG_DFL);  // a second Ctrl-C ends the process at once
}
}  // namespace

void installInterruptHandler() {
  std::signal(SIGINT, onInterrupt);
  std::signal(SIGTERM, onInterrupt);
}

DecodeThread::DecodeThread(FrameSource& source, StageProfiler* profiler, int64_t max_frames,
                           size_t queue_size)
    : source_(source), profiler_(profiler), max_frames_(max_frames), queue_(queue_size) {
  thread_ = std::thread([this] { run(); });
}

DecodeThread::~DecodeThread() {
  stop();
  if (thread_.joinable()) thread_.join();
}

void DecodeThread::run() {
  try {
    for (int64_t n = 0; max_frames_ < 0 || n < max_frames_; ++n) {
      if (g_interrupted.load()) break;
      std::optional<Frame> frame;
      {
        ScopedStage timing(profiler_, Stage::kDecode);
        frame = source_.read();
      }
      if (!frame || !queue_.push(std::move(*frame))) break;
    }
  } catch (...) {
    error_ = std::current_exception();
  }
  queue_.close();
}

void DecodeThread::stop() { queue_.close(); }

void DecodeThread::finish() {
  queue_.close();  // a consumer that stopped early (an interrupt) must not leave it blocked
  if (thread_.joinable()) thread_.join();
  if (error_) std::rethrow_exception(error_);
}

EncodeThread::EncodeThread(FrameSink& sink, StageProfiler* profiler, size_t queue_size)
    : sink_(sink), profiler_(profiler), queue_(queue_size) {
  thread_ = std::thread([this] { run(); });
}

EncodeThread::~EncodeThread() {
  queue_.close();
  if (thread_.joinable()) thread_.join();
}

void EncodeThread::run() {
  try {
    while (auto frame = queue_.pop()) {
      ScopedStage timing(profiler_, Stage::kEncode);
      sink_.write(*frame);
      written_.fetch_add(1);
    }
  } catch (...) {
    error_ = std::current_exception();
    failed_.store(true);
    queue_.close();
  }
}

void EncodeThread::push(Frame frame) {
  if (failed_.load() || !queue_.push(std::move(frame))) {
    finish();
    throw Error("encoder stopped before the end of the input");
  }
}

void EncodeThread::finish() {
  if (finished_) return;
  finished_ = true;
  queue_.close();
  if (thread_.joinable()) thread_.join();
  if (error_) std::rethrow_exception(error_);
  ScopedStage timing(profiler_, Stage::kEncode);
  sink_.close();
}

}  // namespace lapar
