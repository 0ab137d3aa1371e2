#include "tracking/tools/tool_detector.h"

#include <algorithm>

#include "media/error.h"
#include "tracking/storage_file.h"
#include "tracking/tools/marker_detector.h"
#include "tracking/tools/shaft_detector.h"
#include "tracking/tools/trained_detector.h"

namespace lapar {

std::unique_ptr<ToolDetector> createToolDetector(const std::string& spec) {
  if (spec == "shaft") return std::make_unique<ShaftDetector>();
  if (spec == "marker") return std::make_unique<ColourMarkerDetector>(defaultMarkerParams());
  const std::filesystem::path path(spec);
  const std::string ext = path.extension().string();
  if (ext != ".yml" && ext != ".yaml" && ext != ".xml")
    throw UsageError("unknown detector '" + spec +
                     "': expected shaft, marker, or a .yml/.yaml/.xml file (marker colours, a "
                     "trained model or an OpenCV cascade)");
  StorageReader in(path, "a tip detector (marker colours, trained model or cascade)");
  if (in.has("cascade")) return std::make_unique<CascadeTipDetector>(path);
  if (!in.has("detector"))
    in.fail("detector",
            "missing; expected \"marker\" (`lapar calibrate marker`), \"trained\" (`lapar "
            "train-detector`) or an OpenCV <cascade>");
  const std::string kind = in.text("detector");
  if (kind == "marker") return std::make_unique<ColourMarkerDetector>(readMarkerFile(path));
  if (kind == "trained") return std::make_unique<TrainedTipDetector>(loadTipModel(path));
  in.fail("detector", "expected \"marker\" or \"trained\", got \"" + kind + "\"");
}

std::vector<ToolCandidate> suppressNearby(std::vector<ToolCandidate> candidates,
                                          double min_distance_px) {
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const ToolCandidate& a, const ToolCandidate& b) { return a.score > b.score; });
  std::vector<ToolCandidate> kept;
  for (const ToolCandidate& c : candidates) {
    const bool near = std::any_of(kept.begin(), kept.end(), [&](const ToolCandidate& k) {
      return cv::norm(k.tip_px - c.tip_px) < min_distance_px;
    });
    if (!near) kept.push_back(c);
  }
  return kept;
}

}  // namespace lapar
