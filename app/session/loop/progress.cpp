#include "app/session/loop/progress.h"

#include <unistd.h>

#include <algorithm>

namespace lapar {
namespace {

std::string formatDuration(double seconds) {
  const int s = static_cast<int>(seconds + 0.5);
  char buffer[32];
  if (s >= 3600)
    std::snprintf(buffer, sizeof(buffer), "%d:%02d:%02d", s / 3600, s / 60 % 60, s % 60);
  else
    std::snprintf(buffer, sizeof(buffer), "%d:%02d", s / 60, s % 60);
  return buffer;
}

}  // namespace

ProgressReporter::ProgressReporter(std::string label, int64_t total_frames, std::FILE* out)
    : label_(std::move(label)),
      total_(total_frames),
      out_(out),
      terminal_(isatty(fileno(out)) != 0),
      start_(Clock::now()),
      last_print_(start_) {}

std::string ProgressReporter::formatLine(const std::string& label, int64_t done, int64_t total,
                                         double elapsed_s, bool bar) {
  const double fps = elapsed_s > 0 ? done / elapsed_s : 0.0;
  char buffer[256];
  std::string line = label + " ";
  if (total > 0) {
    const double fraction = std::clamp(static_cast<double>(done) / total, 0.0, 1.0);
    if (bar) {
      const int width = 28, filled = static_cast<int>(fraction * width + 0.5);
      line.push_back('[');
      line.append(filled, '#').append(width - filled, '.').append("] ");
    }
    const double eta = fps > 0 ? (total - done) / fps : 0.0;
    std::snprintf(buffer, sizeof(buffer), "%lld/%lld frames (%.0f%%), %.1f fps, ETA %s",
                  static_cast<long long>(done), static_cast<long long>(total), fraction * 100,
                  fps, formatDuration(std::max(0.0, eta)).c_str());
  } else {
    std::snprintf(buffer, sizeof(buffer), "%lld frames, %.1f fps, %s elapsed",
                  static_cast<long long>(done), fps, formatDuration(elapsed_s).c_str());
  }
  return line + buffer;
}

void ProgressReporter::update(int64_t frames_done) {
  const auto now = Clock::now();
  const auto interval = terminal_ ? std::chrono::milliseconds(250) : std::chrono::seconds(2);
  if (now - last_print_ < interval) return;
  last_print_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const std::string line = formatLine(label_, frames_done, total_, elapsed, terminal_);
  if (terminal_)
    std::fprintf(out_, "\r%s\x1b[K", line.c_str());
  else
    std::fprintf(out_, "%s\n", line.c_str());
  std::fflush(out_);
}

void ProgressReporter::finish(int64_t frames_done) {
  const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
  const std::string line = formatLine(label_, frames_done, -1, elapsed, false);
  std::fprintf(out_, terminal_ ? "\r%s\x1b[K\n" : "%s\n", line.c_str());
  std::fflush(out_);
}

}  // namespace lapar
