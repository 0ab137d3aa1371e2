#pragma once
// StageProfiler: wall time spent in each pipeline stage (decode, track, upload, draw,
// convert, readback, encode), summed across frames; thread-safe so each pipeline thread adds its own.
// `lapar render --profile` prints the table.

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>

namespace lapar {

// kTrack: what decides the frame's overlays (a lesson's anchor and tip tracking, its player).
enum class Stage { kDecode, kTrack, kUpload, kDraw, kConvert, kReadback, kEncode, kCount };

class StageProfiler {
 public:
  void add(Stage stage, std::chrono::nanoseconds duration) {
    auto& slot = slots_[static_cast<size_t>(stage)];
    slot.total_ns.fetch_add(duration.count(), std::memory_order_relaxed);
    slot.calls.fetch_add(1, std::memory_order_relaxed);
  }
  double totalMs(Stage stage) const;
  int64_t calls(Stage stage) const;
  // A table: stage, total ms, ms per frame, share of the wall time.
  std::string report(int64_t frames, double wall_s) const;

 private:
  struct Slot {
    std::atomic<int64_t> total_ns{0};
    std::atomic<int64_t> calls{0};
  };
  std::array<Slot, static_cast<size_t>(Stage::kCount)> slots_;
};

// Times a scope into a profiler (no-op when the profiler is null).
class ScopedStage {
 public:
  ScopedStage(StageProfiler* profiler, Stage stage)
      : profiler_(profiler), stage_(stage), start_(std::chrono::steady_clock::now()) {}
  ~ScopedStage() {
    if (profiler_) profiler_->add(stage_, std::chrono::steady_clock::now() - start_);
  }
  ScopedStage(const ScopedStage&) = delete;
  ScopedStage& operator=(const ScopedStage&) = delete;

 private:
  StageProfiler* profiler_;
  Stage stage_;
  std::chrono::steady_clock::time_point start_;
};

const char* stageName(Stage stage);

}  // namespace lapar
