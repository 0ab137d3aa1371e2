#pragma once
// ShaftDetector: marker-free tips from the instrument's own geometry. Laparoscopic shafts are
// dark, low-saturation bars that enter the view through the image border, over tissue that is
// saturated red, pink or yellow. On a downscaled frame it segments dark grey pixels, closes and
// opens the mask, keeps elongated components that touch the border at one end only (a strip of
// dark floor along an edge touches it along its length; the black outside of the picture,
// a letterbox's thin bars included, counts as border), and fits their principal axis. At full
// resolution (halved until the shaft is at most 48 px wide: a close-up at 720p would cost most
// of the frame), around the distal end, it then finds the neck (where the dark shaft ends) and
// the metallic jaws beyond it. The closed-jaw tip lies on the instrument's axis one blade length
// past the neck: each blade pivots at the neck, so its far end lies one blade length from it, open
// or closed. The axis there is the bisector of the two blades (they open symmetrically about it),
// or the shaft's centre line when one blade is cut short.
//
// Expected usage:
//   ShaftDetector detector;                       // ShaftDetectorParams{} suits 5 mm graspers
//   for (auto& c : detector.detect(bgr)) ...      // c.shaft_dir says which side it came from
//
// An instrument whose shaft has left the view is found from its metal jaws alone (bright
// neutral blades cut by the border; two blades meet at the pivot outside the view), with a
// lower score. A blade whose partner the segmentation lost (seen edge-on, thin) has it looked
// for at full resolution, along lines through a common pivot.
//
// It does NOT tell left from right (ToolTracker does, from shaft_dir), separate two shafts that
// cross (one merged blob is dropped; the tracker carries both tips), or use colour markers.

#include <optional>

#include "tracking/tools/tool_detector.h"
#include "tracking/tools/tool_geometry.h"

namespace lapar {

struct ShaftDetectorParams {
  int work_width_px = 320;        // segmentation width (frames are downscaled to it)
  int dark_max = 110;             // max(B,G,R) of a shaft pixel
  int dark_chroma_max = 24;       // max - min of a shaft pixel (black plastic is neutral; dark
                                  // or vignetted tissue keeps its colour)
  double sat_max = 0.40;          // (max - min) / max of a jaw pixel
  int grey_chroma_max = 28;       // max - min of a jaw pixel (metal; pale tissue is pinker)
  // The outside of the picture (endoscope ring, letterbox, a black corner past the plate): the
  // darkest values on the image border, when at least outside_ring_frac of the border is that
  // dark, up to outside_margin levels above them, in regions wider than a shaft that run along
  // the border (close-up shafts can be the border's darkest values, but they cross it). It is
  // not shaft, and a shaft cut by it enters the view there as through the border.
  double outside_ring_frac = kOutsideBorderFraction;
  int outside_max = kOutsideMaxLevel;  // darkest border level that still counts as "no picture"
  int outside_margin = kOutsideNoise;
  int morph_px = 5;               // closing then opening kernel at the working width
  double min_length_frac = 0.045;  // shortest visible shaft, as a fraction of the frame diagonal
  double min_elongation = 1.5;    // length / width of the shaft blob
  double stub_elongation = 2.2;   // below it, a blob counts only with jaws beyond its end
  double min_width_frac = 0.012;  // thinnest shaft, as a fraction of the frame width
  double jaw_length_diameters = 14.0 / 5.5;  // jaw length over shaft diameter (closed jaws)
  double max_opening_deg = 40;    // widest jaw opening considered
  int max_tools = 2;
  bool lone_jaws = true;          // also instruments whose shaft has left the view (jaws only)
  int metal_min = 60;             // max(B,G,R) of a lone jaw's pixel
  int metal_chroma_max = 20;      // max - min of a lone jaw's pixel (vignetted tissue: ~30)
};

class ShaftDetector : public ToolDetector {
 public:
  explicit ShaftDetector(ShaftDetectorParams params = {});
  std::vector<ToolCandidate> detect(const cv::Mat& bgr, const cv::Rect& search_px = {}) override;
  std::string name() const override { return "shaft"; }
  const ShaftDetectorParams& params() const { return params_; }

 private:
  struct Shaft;
  void markOutside(const cv::Mat& work, int margin);  // fills outside_ and frame_
  std::vector<Shaft> findShafts(const cv::Mat& bgr);
  std::vector<ToolCandidate> findLoneJaws(const cv::Mat& bgr,
                                          const std::vector<ToolCandidate>& found);
  // nullopt when no tip is seen (the shaft stays dark to the image's edge).
  std::optional<ToolCandidate> refineTip(const cv::Mat& bgr, const Shaft& shaft) const;
  // refineTip on the frame halved until the shaft is at most kMaxRefineWidthPx wide.
  std::optional<ToolCandidate> refineTipAtWidth(const cv::Mat& bgr, const Shaft& shaft);

  ShaftDetectorParams params_;
  cv::Mat small_, mask_, outside_, frame_, labels_, stats_, centroids_;
  std::vector<cv::Mat> halved_;  // this frame's halvings, made when a wide shaft needs them
};

}  // namespace lapar
