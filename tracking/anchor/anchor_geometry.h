#pragma once
// Robust motion-model fits for anchors and the sanity checks a fitted model must pass before
// any content is drawn with it: area ratio, corner order / convexity, conditioning and
// perspective. A check failing is a reason to call the anchor lost, never to "fix" the model.
//
// Pure functions on points and 3x3 matrices; no images, no state.

#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>
#include <opencv2/core/types.hpp>

#include "tracking/anchor/anchor_region.h"

namespace lapar {

struct ModelFit {
  bool ok = false;
  cv::Matx33d h = cv::Matx33d::eye();  // src -> dst
  std::vector<uchar> inliers;          // per correspondence, 1 = inlier
  int inlier_count = 0;
  double rms_px = 0.0;                 // reprojection error over the inliers
};

// Robust fit of `model` taking src[i] to dst[i]: USAC MAGSAC++ for homographies, RANSAC for
// similarities, a consensus search for translations; then a least-squares refit on the points
// within `threshold_px`. ok is false with fewer than 2x the minimal sample or no consensus.
ModelFit fitModel(MotionModel model, const std::vector<cv::Point2f>& src,
                  const std::vector<cv::Point2f>& dst, double threshold_px);

// Reprojection error of each correspondence under h.
std::vector<double> residuals(const cv::Matx33d& h, const std::vector<cv::Point2f>& src,
                              const std::vector<cv::Point2f>& dst);

enum class GeometryFault {
  kNone,
  kNotFinite,     // NaN / inf entries or a zero scale
  kPerspective,   // a corner at or behind the horizon, or depth varying too much over the region
  kFlipped,       // the region seen mirrored (corner order reversed)
  kNotConvex,     // the region's corners no longer make a convex quadrilateral
  kAreaRatio,     // the region grew or shrank implausibly
  kConditioning,  // stretched much more in one direction than the other
};
std::string toString(GeometryFault fault);

struct GeometryLimits {
  double min_area_ratio = 1.0 / 36;  // mapped area / reference area (scale 1/6 .. 6)
  double max_area_ratio = 36.0;
  double max_anisotropy = 4.0;       // singular value ratio of the local Jacobian
  double max_depth_ratio = 2.0;      // largest / smallest homogeneous w over the corners
};

// Checks h (reference -> frame) on the four corners of the region's bounding box, `quad`, in
// the reference frame's pixels (in QuadItem order: tl, tr, br, bl).
GeometryFault checkGeometry(const cv::Matx33d& h, const std::vector<cv::Point2d>& quad,
                            const GeometryLimits& limits = {});

// Frame-to-frame plausibility: how much the region's area changed between two models (ratio
// >= 1, the larger over the smaller), for catching sudden jumps.
double areaChange(const cv::Matx33d& before, const cv::Matx33d& after,
                  const std::vector<cv::Point2d>& quad);

// Largest displacement of the quad's corners between two models, in frame pixels.
double cornerShift(const cv::Matx33d& a, const cv::Matx33d& b, const std::vector<cv::Point2d>& quad);

// The four corners of a box, in QuadItem order.
std::vector<cv::Point2d> boxCorners(const cv::Rect2d& box);
std::vector<cv::Point2d> mapPoints(const cv::Matx33d& h, const std::vector<cv::Point2d>& points);

// A model from a 2x3 affine matrix, and a pure translation / similarity for the baselines.
cv::Matx33d fromAffine(const cv::Mat& affine_2x3);
cv::Matx33d translation(double dx, double dy);
// Scale s about `centre`, then shift by (dx, dy).
cv::Matx33d scaleAbout(const cv::Point2d& centre, double s, double dx, double dy);

// Whether `p`, rounded to a pixel, lies on a non-zero pixel of the 8-bit `mask`: false outside
// it, and for an empty mask.
bool onMask(const cv::Mat& mask, const cv::Point2d& p);

}  // namespace lapar
