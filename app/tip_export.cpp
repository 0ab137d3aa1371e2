#include "app/tip_export.h"

#include <cstdio>
#include <map>

#include "app/pipeline.h"
#include "app/progress.h"
#include "media/error.h"
#include "media/frame_source.h"
#include "tracking/tool_tracker.h"

namespace lapar {

constexpr const char* kTipsCsvHeader =
    "frame,t_s,tool,x_px,y_px,x_mm,y_mm,z_mm,state,confidence\n";

TipCsvWriter::TipCsvWriter(const std::string& path) : path_(path), out_(path) {
  if (!out_) throw Error("--tips " + path + ": cannot write the file");
  out_ << kTipsCsvHeader;
}

std::string tipCsvRow(int64_t frame, double t_s, const ToolState& tool) {
  char buffer[320];
  int n = std::snprintf(buffer, sizeof(buffer), "%lld,%.6f,%s,", static_cast<long long>(frame),
                        t_s, tool.id.c_str());
  std::string row(buffer, n);
  if (tool.visibility != ToolVisibility::kOutOfView) {
    n = std::snprintf(buffer, sizeof(buffer), "%.3f,%.3f,", tool.tip_px.x, tool.tip_px.y);
    row.append(buffer, n);
  } else {
    row.append(",,");
  }
  if (tool.tip_mm && tool.visibility != ToolVisibility::kOutOfView) {
    n = std::snprintf(buffer, sizeof(buffer), "%.3f,%.3f,%.3f,", tool.tip_mm->x, tool.tip_mm->y,
                      tool.tip_mm->z);
    row.append(buffer, n);
  } else {
    row.append(",,,");
  }
  n = std::snprintf(buffer, sizeof(buffer), "%s,%.3f\n", toString(tool.visibility).c_str(),
                    tool.confidence);
  return row.append(buffer, n);
}

void TipCsvWriter::write(int64_t frame, double t_s, const std::vector<ToolState>& tools) {
  for (const ToolState& t : tools) out_ << tipCsvRow(frame, t_s, t);
}

void TipCsvWriter::close() {
  out_.close();
  if (!out_) throw Error("--tips " + path_ + ": write failed");
}

int trackTips(const std::string& input, const std::string& detector, const std::string& tips_csv,
              int64_t max_frames) {
  installInterruptHandler();
  ToolTracker tracker(createToolDetector(detector));
  TipCsvWriter out(tips_csv);
  auto source = openFrameSource(input);
  const int64_t total = max_frames >= 0 ? max_frames : source->info().frame_count;
  ProgressReporter progress("track tips", total);
  std::map<std::string, int64_t> visible;
  int64_t count = 0, first_pts = -1;
  while (!g_interrupted.load() && (max_frames < 0 || count < max_frames)) {
    auto frame = source->read();
    if (!frame) break;
    if (first_pts < 0) first_pts = frame->pts_us;
    const std::vector<ToolState> states = tracker.update(*frame);
    out.write(frame->index, (frame->pts_us - first_pts) / 1e6, states);
    for (const ToolState& s : states) visible[s.id] += s.visibility == ToolVisibility::kVisible;
    progress.update(++count);
  }
  out.close();
  progress.finish(count);
  for (const std::string& id : tracker.params().tools)
    std::fprintf(stderr, "%s: tip visible in %lld of %lld frames\n", id.c_str(),
                 static_cast<long long>(visible[id]), static_cast<long long>(count));
  std::fprintf(stderr, "wrote %lld frames x %zu tools (%s detector) to %s\n",
               static_cast<long long>(count), tracker.params().tools.size(),
               tracker.detector().name().c_str(), tips_csv.c_str());
  return g_interrupted.load() ? 130 : 0;
}

}  // namespace lapar
