#pragma once
// Synthetic frames for the tip tests: seeded tissue-coloured texture with instruments drawn on
// it (a dark shaft from outside the frame, grey metal jaws, optionally a coloured band), so
// that every tip is known exactly. The tip is the far end of the closed jaws (with open jaws:
// where it would be if they closed, one blade length from the neck along the axis).

#include <optional>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

namespace lapar::test {

struct DrawnTool {
  cv::Point2d tip;                // closed-jaw tip, frame pixels
  cv::Point2d trocar;             // a point the shaft runs to (outside the frame)
  double width_px = 12;           // shaft diameter
  double jaw_px = 30;             // jaw length (each blade's, pivoting at the neck)
  double opening_deg = 0;         // each blade's angle off the axis (0: closed jaws)
  std::optional<cv::Scalar> band; // BGR colour of a marker band just behind the jaws
  double band_px = 24;            // band length along the shaft
  double shaft_turn_deg = 0;      // the shaft drawn this far off the jaws' axis, about the neck
                                  // (what a short stretch of shaft in view can look like)
};

// Reddish, speckled, seeded (BGR, CV_8UC3).
cv::Mat tissue(cv::Size size, uint64_t seed);

// Fills a convex polygon with sub-pixel corners, anti-aliased.
void fillQuad(cv::Mat& image, const std::vector<cv::Point2d>& corners, const cv::Scalar& bgr);

// Draws the tool over `image` (shaft, jaws, band) with sub-pixel accuracy.
void drawTool(cv::Mat& image, const DrawnTool& tool);

// Where the band's distal end lies (the jaws' base, the neck).
cv::Point2d neckOf(const DrawnTool& tool);

// A tool wearing a marker band of `band` (BGR) three shaft widths long: the axis of a shorter
// band, extrapolated over the jaws, errs by more than 2 px.
DrawnTool bandedTool(const cv::Point2d& tip, const cv::Point2d& trocar, const cv::Scalar& band);
// The middle of its band (where a user marks it).
cv::Point2d bandCentre(const DrawnTool& tool);

}  // namespace lapar::test
