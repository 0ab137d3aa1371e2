#include "tracking/anchor/anchor_tracker.h"

#include "media/error.h"
#include "tracking/anchor/anchor_baselines.h"
#include "tracking/anchor/lk_anchor_tracker.h"

namespace lapar {

TrackerMethod parseTrackerMethod(const std::string& name) {
  if (name == "lapar") return TrackerMethod::kLapar;
  if (name == "thesis") return TrackerMethod::kThesis;
  if (name == "csrt") return TrackerMethod::kCsrt;
  if (name == "kcf") return TrackerMethod::kKcf;
  throw UsageError("unknown tracking method '" + name + "': expected lapar, thesis, csrt or kcf");
}

std::string toString(TrackerMethod method) {
  switch (method) {
    case TrackerMethod::kLapar: return "lapar";
    case TrackerMethod::kThesis: return "thesis";
    case TrackerMethod::kCsrt: return "csrt";
    case TrackerMethod::kKcf: return "kcf";
  }
  return "unknown";
}

std::unique_ptr<AnchorTracker> createAnchorTracker(TrackerMethod method,
                                                   const LaparTrackerParams& params) {
  switch (method) {
    case TrackerMethod::kLapar: return std::make_unique<LkAnchorTracker>(params);
    case TrackerMethod::kThesis: return std::make_unique<ThesisPointTracker>();
    case TrackerMethod::kCsrt: return std::make_unique<OpenCvBoxTracker>(BoxTrackerKind::kCsrt);
    case TrackerMethod::kKcf: return std::make_unique<OpenCvBoxTracker>(BoxTrackerKind::kKcf);
  }
  throw UsageError("unknown tracking method");
}

}  // namespace lapar
