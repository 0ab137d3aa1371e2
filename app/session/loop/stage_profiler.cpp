#include "app/session/loop/stage_profiler.h"

#include <cstdio>

namespace lapar {

const char* stageName(Stage stage) {
  switch (stage) {
    case Stage::kDecode: return "decode";
    case Stage::kTrack: return "track";
    case Stage::kUpload: return "upload";
    case Stage::kDraw: return "draw";
    case Stage::kConvert: return "convert";
    case Stage::kReadback: return "readback";
    case Stage::kEncode: return "encode";
    case Stage::kCount: break;
  }
  return "?";
}

double StageProfiler::totalMs(Stage stage) const {
  return slots_[static_cast<size_t>(stage)].total_ns.load() / 1e6;
}

int64_t StageProfiler::calls(Stage stage) const {
  return slots_[static_cast<size_t>(stage)].calls.load();
}

std::string StageProfiler::report(int64_t frames, double wall_s) const {
  std::string out = "stage       total ms   ms/frame   % of wall\n";
  char line[128];
  for (int i = 0; i < static_cast<int>(Stage::kCount); ++i) {
    const Stage stage = static_cast<Stage>(i);
    const double ms = totalMs(stage);
    std::snprintf(line, sizeof(line), "%-10s %9.1f %10.2f %10.1f\n", stageName(stage), ms,
                  frames > 0 ? ms / frames : 0.0, wall_s > 0 ? ms / (wall_s * 10) : 0.0);
    out += line;
  }
  std::snprintf(line, sizeof(line), "wall       %9.1f %10.2f   (%lld frames; stages overlap on threads)\n",
                wall_s * 1e3, frames > 0 ? wall_s * 1e3 / frames : 0.0,
                static_cast<long long>(frames));
  return out + line;
}

}  // namespace lapar
