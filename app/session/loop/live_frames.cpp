#include "app/session/loop/live_frames.h"

#include "app/session/loop/pipeline.h"

namespace lapar {

LiveFrames::LiveFrames(FrameSource& source) : source_(source), queue_(1) {
  thread_ = std::thread([this] { run(); });
}

LiveFrames::~LiveFrames() {
  queue_.close();
  setPaused(false);
  thread_.join();
}

void LiveFrames::setPaused(bool paused) {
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

void LiveFrames::rethrow() const {
  if (error_) std::rethrow_exception(error_);
}

LiveFrames::Clock::duration LiveFrames::waitWhilePaused() {
  std::unique_lock lock(mutex_);
  resumed_.wait(lock, [&] { return !paused_; });
  return paused_total_;
}

void LiveFrames::run() {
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

}  // namespace lapar
