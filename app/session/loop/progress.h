#pragma once
// ProgressReporter: progress of a long job on stderr. On a terminal it redraws one bar line
// (frames, fps, ETA); otherwise (logs, CI) it prints a plain line every few seconds.

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace lapar {

class ProgressReporter {
 public:
  // total_frames < 0 when unknown (no ETA then).
  ProgressReporter(std::string label, int64_t total_frames, std::FILE* out = stderr);
  void update(int64_t frames_done);
  void finish(int64_t frames_done);

  // Exposed for tests: the text shown for a state.
  static std::string formatLine(const std::string& label, int64_t done, int64_t total,
                                double elapsed_s, bool bar);

 private:
  using Clock = std::chrono::steady_clock;
  std::string label_;
  int64_t total_;
  std::FILE* out_;
  bool terminal_;
  Clock::time_point start_;
  Clock::time_point last_print_;
};

}  // namespace lapar
