#pragma once
// ShaftDetector: marker-free tips from the instrument's own geometry. Laparoscopic shafts are
// dark, low-saturation bars that enter the view through the image border, over tissue that is
// saturated red, pink or yellow. On a downscaled frame it segments dark grey pixels, closes and
// opens the mask, keeps elongated components that touch the border at one end only (a strip of
// dark floor along an edge touches it along its length), and fits their principal axis. At
// full resolution, around the distal end, it then finds the neck (where the dark shaft ends)
// and the metallic jaws beyond it; with open jaws the closed-jaw tip lies on the axis past the
// blades' midpoint, at neck + (midpoint - neck) / cos(opening), where the opening follows from
// the blades' separation and the jaw length (a multiple of the measured shaft width).
//
// Expected usage:
//   ShaftDetector detector;                       // ShaftDetectorParams{} suits 5 mm graspers
//   for (auto& c : detector.detect(bgr)) ...      // c.shaft_dir says which side it came from
//
// It does NOT tell left from right (ToolTracker does, from shaft_dir), separate two shafts that
// cross (one merged blob is dropped; the tracker carries both tips), or use colour markers.

#include "tracking/tool_detector.h"

namespace lapar {

struct ShaftDetectorParams {
  int work_width_px = 320;        // segmentation width (frames are downscaled to it)
  int dark_max = 110;             // max(B,G,R) of a shaft pixel
  double sat_max = 0.40;          // (max - min) / max of a shaft or jaw pixel
  int morph_px = 5;               // closing then opening kernel at the working width
  double min_length_frac = 0.07;  // shortest visible shaft, as a fraction of the frame diagonal
  double min_elongation = 2.5;    // length / width of the shaft blob
  double min_width_frac = 0.012;  // thinnest shaft, as a fraction of the frame width
  double jaw_length_diameters = 14.0 / 5.5;  // jaw length over shaft diameter (closed jaws)
  double max_opening_deg = 40;    // widest jaw opening considered
  int max_tools = 2;
};

class ShaftDetector : public ToolDetector {
 public:
  explicit ShaftDetector(ShaftDetectorParams params = {});
  std::vector<ToolCandidate> detect(const cv::Mat& bgr, const cv::Rect& search_px = {}) override;
  std::string name() const override { return "shaft"; }

 private:
  struct Shaft;
  std::vector<Shaft> findShafts(const cv::Mat& bgr);
  ToolCandidate refineTip(const cv::Mat& bgr, const Shaft& shaft) const;

  ShaftDetectorParams params_;
  cv::Mat small_, mask_, labels_, stats_, centroids_;
};

}  // namespace lapar
