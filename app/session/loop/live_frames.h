#pragma once
// LiveFrames: a source's frames as they come, for a live view (`lapar play`), newest first: a
// file is paced by its timestamps (real time), a camera by itself; whatever the GL thread has
// not taken when a newer frame arrives is dropped. A file can be paused: reading stops and the
// pacing resumes where it left off; its frames' pts then run on the session's clock (the
// video's time plus the time spent paused).

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>

#include "media/bounded_queue.h"
#include "media/frame_source.h"

namespace lapar {

class LiveFrames {
 public:
  explicit LiveFrames(FrameSource& source);
  ~LiveFrames();
  LiveFrames(const LiveFrames&) = delete;
  LiveFrames& operator=(const LiveFrames&) = delete;

  // The newest frame not yet taken; nullopt at the end (or after an error: see rethrow).
  std::optional<Frame> next() { return queue_.pop(); }
  bool pausable() const { return !source_.live(); }
  void setPaused(bool paused);
  // Frames dropped because a newer one arrived first.
  int64_t dropped() const { return dropped_.load(); }
  // Rethrows a read error, if any.
  void rethrow() const;

 private:
  using Clock = std::chrono::steady_clock;

  // Waits while paused; returns the time spent paused so far.
  Clock::duration waitWhilePaused();
  void run();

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

}  // namespace lapar
