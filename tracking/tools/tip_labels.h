#pragma once
// Tip labels: the training-label CSV that `lapar train-detector` learns from and bench/eval_tips
// scores against. Header `frame,tool,x_px,y_px`, frame index from 0 in the video, one row per
// visible tip (frames without rows have no visible tip). Errors (lapar::Error) say
// file:line:column and what was expected.
//
// It does NOT read the videos the labels belong to.

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

namespace lapar {

struct TipLabel {
  std::string tool;
  cv::Point2d tip_px;
};

struct TipLabels {
  std::string source;
  std::map<int64_t, std::vector<TipLabel>> frames;  // frame index -> its visible tips
  size_t count = 0;                                  // rows
  int64_t lastFrame() const { return frames.empty() ? -1 : frames.rbegin()->first; }
};

TipLabels readTipLabels(const std::filesystem::path& path);
TipLabels parseTipLabels(const std::string& text, const std::string& source);

// "A:B" (frames A..B-1), "A:" (from A on) or "" (all) -> [first, end); UsageError otherwise.
struct FrameRange {
  int64_t first = 0;
  int64_t end = INT64_MAX;
  bool contains(int64_t frame) const { return frame >= first && frame < end; }
};
FrameRange parseFrameRange(const std::string& option, const std::string& text);

}  // namespace lapar
