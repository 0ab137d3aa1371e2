#pragma once
// ToolDetector: finds instrument tips in one frame, with no memory of earlier frames. Three
// kinds sit behind this interface (DESIGN.md, "Instrument tips"):
//   - colour markers (thesis ch. IV: H-S segmentation, opening, components; marker_detector.h),
//   - marker-free shaft geometry (dark / low-saturation shaft, line fit, distal end;
//     shaft_detector.h),
//   - a trained sliding-window classifier or an OpenCV cascade (ch. VI; trained_detector.h).
//
// Expected usage:
//   auto detector = createToolDetector("shaft");          // or "marker", "model.yml", "x.xml"
//   for (const ToolCandidate& c : detector->detect(bgr)) ...
//
// It does NOT keep identities, smooth, or carry tips through occlusions: ToolTracker does.

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

namespace lapar {

struct ToolCandidate {
  cv::Point2d tip_px;
  // Unit vector from the tip along the shaft towards the trocar; (0, 0) when unknown.
  cv::Vec2d shaft_dir;
  cv::Rect2d box_px;      // what the detector saw (marker blob, jaws, classifier window)
  double width_px = 0;    // apparent width across the shaft (marker or shaft); 0 when unknown
  double score = 0;       // 0..1, higher is surer
  std::string label;      // the instrument when the detector knows it (a marker's colour)
  bool tip_seen = true;   // false: only where the shaft ends was seen (the jaws hidden)
  // true: the far end of one blade of open jaws whose partner was not seen (past the border);
  // the tip lies off it by up to the opening, and shaft_dir is the blade's own direction.
  bool one_blade = false;
  // one_blade, and thinner than closed jaws seen as one blob: it cannot be the whole jaws.
  bool thin_blade = false;
  // How far the closed-jaw tip lies past the jaws' pivot (the blades' length), when the
  // detector saw where they pivot; 0 when unknown.
  double jaw_length_px = 0;
};

class ToolDetector {
 public:
  virtual ~ToolDetector() = default;
  // bgr: CV_8UC3. search_px: the part of the frame to look in (empty: all of it); candidates
  // outside it may still be returned. Candidates come best first.
  virtual std::vector<ToolCandidate> detect(const cv::Mat& bgr,
                                            const cv::Rect& search_px = {}) = 0;
  // A second look for one instrument inside search_px at the detector's lower bar, for a
  // tracker whose track got no candidate this frame (the gate makes a weaker hit credible).
  // Empty when the detector has no lower bar.
  virtual std::vector<ToolCandidate> redetect(const cv::Mat& /*bgr*/, const cv::Rect& /*search_px*/,
                                              const std::string& /*tool*/) {
    return {};
  }
  virtual std::string name() const = 0;
  // The instruments its candidates' labels name (marker colours, trained parts); empty when
  // its candidates are unlabelled.
  virtual std::vector<std::string> tools() const { return {}; }
};

// "shaft" (marker-free, the default), "marker" (the default marker colours: green tape on the
// left instrument, blue on the right), or a file: a marker colour file (`lapar calibrate
// marker`), a trained model (`lapar train-detector`) or an OpenCV cascade XML. Throws
// lapar::Error naming the file and what is wrong with it; UsageError for an unknown name.
std::unique_ptr<ToolDetector> createToolDetector(const std::string& spec);

// Keeps candidates at least min_distance_px apart, best score first (greedy suppression).
std::vector<ToolCandidate> suppressNearby(std::vector<ToolCandidate> candidates,
                                          double min_distance_px);

}  // namespace lapar
