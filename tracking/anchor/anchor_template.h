#pragma once
// AnchorTemplate: what an anchor remembers of its reference frame, and the two ways of finding
// it again: registration (direct alignment of the reference patch with the current frame,
// starting from a guess) and ORB descriptors for matching anywhere in a frame.
//
// Registration warps the frame into the template's coordinates with the guess, matches the
// reference's corner features there with pyramidal LK (after a gain/bias correction for
// lighting), and fits a small correction to the guess. It is both the drift correction and the
// check that the content under the model still looks like the reference: an instrument lying
// over the region, or a wrong guess, gives few inliers.
//
// Immutable after construction; registration allocates per call (small patches only).

#include <optional>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>
#include <opencv2/core/types.hpp>

#include "tracking/anchor/anchor_region.h"
#include "tracking/anchor/frame_pyramid.h"

namespace lapar {

struct TemplateParams {
  double min_support_px = 96;       // small regions are tracked on a region grown to this size
  double max_template_px = 256;     // larger regions are registered on a downscaled template
  int max_corners = 64;             // corner features in the support region
  cv::Size window{11, 11};          // LK window of registration
  int max_level = 2;                // registration pyramid: 3 levels (about +-20 px of slack)
  double max_fb_px = 1.0;           // forward-backward disagreement allowed (template pixels)
  double fit_threshold_px = 1.0;    // inlier threshold of the correction (template pixels)
  double acquire_min_px = 240;      // ORB keypoints come from the region grown to this size
  int acquire_features = 300;
  // Copies of the template blurred by these sigmas (template pixels): registration uses the
  // one whose sharpness matches the frame's, as LK between a sharp and a blurred patch fails.
  std::vector<double> blur_levels_px = {0.0, 1.0, 1.8, 2.8, 4.0};
  // Glare: specular highlights saturate and stay with the endoscope's light, not the tissue, so
  // pixels this bright (grey level) in the reference or the frame, and a margin round them,
  // take no part in features, exposure or appearance. 256 turns the rule off.
  int glare_level = 235;
  int glare_margin_px = 4;
  // A region whose cells are all flatter than the absolute texture floor (a blurred reference)
  // is judged on its own most textured cells: those with at least this fraction of the
  // median cell variance. 0 turns the rule off.
  double relative_texture = 0.25;
};

// Pixels at or above `level`, grown by `margin_px` (CV_8U, 255 = glare).
cv::Mat glareMask(const cv::Mat& grey, int level, int margin_px);
// Replaces the glare pixels of `grey` with a smooth average of the pixels round them.
void fillGlare(cv::Mat& grey, const cv::Mat& glare);

struct Registration {
  bool ok = false;
  cv::Matx33d h = cv::Matx33d::eye();   // refined reference -> frame
  int corners = 0;                      // the template's corner features
  int visible = 0;                      // of them, inside the frame under the guess
  int inliers = 0;                      // agreeing with the fitted correction
  double rms_px = 0.0;                  // of the inliers, template pixels
  double ncc = 0.0;                     // appearance match over the visible support, -1..1
  double clear_fraction = 0.0;          // of the textured cells of the support, those matching
                                        // well (an instrument over the rest lowers only ncc)
  std::vector<cv::Point2f> frame_points;  // per corner: where it was found (frame pixels)
  std::vector<uchar> measured;            // per corner: 1 when frame_points holds a position
  std::vector<uchar> inlier;              // per corner
};

class AnchorTemplate {
 public:
  // `reference` is the reference frame in grey. Throws lapar::Error when the region has too
  // little texture to be tracked.
  AnchorTemplate(const AnchorSpec& spec, const cv::Mat& reference, const TemplateParams& params);

  const AnchorSpec& spec() const { return spec_; }
  const TemplateParams& params() const { return params_; }
  cv::Size referenceSize() const { return reference_size_; }
  // The tracked support region and its bounding box's corners (reference pixels).
  const std::vector<cv::Point2d>& support() const { return support_; }
  const std::vector<cv::Point2d>& quad() const { return quad_; }
  // Corner features, reference pixels.
  const std::vector<cv::Point2f>& corners() const { return corners_; }
  // ORB keypoints (reference pixels) and their descriptors.
  const std::vector<cv::Point2f>& keypointPositions() const { return keypoint_positions_; }
  const cv::Mat& descriptors() const { return descriptors_; }

  // Refines `guess` (reference -> frame) against the frame. Up to two rounds when the first
  // correction is large. Corners that `mask` (frame size, non-zero = instrument; optional)
  // covers under the guess are left out. `max_level` < 0 uses params' pyramid; a guess known
  // to within a pixel or two is better refined on level 0 alone, where an instrument over part
  // of the region spoils fewer LK windows than on the coarse levels.
  Registration registerTo(const FramePyramid& frame, const cv::Matx33d& guess,
                          const cv::Mat& mask = {}, int max_level = -1) const;

 private:
  struct Blurred {
    std::vector<cv::Mat> pyramid;  // LK pyramid with derivatives
    double sharpness = 0.0;        // mean squared gradient over the support
  };
  // The template at one resolution: a region seen much smaller in the frame than in the
  // reference is registered on a coarser one.
  struct Scale {
    double t = 1.0;                         // template pixels per reference pixel
    cv::Matx33d to_reference;               // template pixels -> reference pixels
    cv::Mat patch;                          // grey, support bbox + margin
    cv::Mat support_mask;                   // 255 inside the support
    cv::Mat glare;                          // 255 where the reference shows glare
    std::vector<Blurred> blurred;           // per blur level, the sharpest first
    std::vector<cv::Point2f> corners;       // the corner features, template pixels
  };
  struct View;  // the template scale and frame level one registration samples
  Scale makeScale(const cv::Mat& reference, double t) const;
  Registration registerOnce(const FramePyramid& frame, const cv::Matx33d& guess,
                            const cv::Mat& mask, int max_level) const;
  std::optional<View> viewFor(const FramePyramid& frame, const cv::Matx33d& guess) const;
  std::vector<uchar> usableCorners(const View& view, const cv::Mat& mask,
                                   Registration& result) const;
  std::vector<cv::Point> supportSamples(const View& view) const;
  const Blurred* matchAppearance(const Scale& scale, const std::vector<cv::Point>& grid,
                                 cv::Mat& warped, Registration& result) const;
  void excludeGlare(const Scale& scale, cv::Mat& warped, std::vector<cv::Point>& grid,
                    std::vector<uchar>& usable) const;
  void detectCorners();
  void computeDescriptors(const cv::Mat& reference);
  double sharpness(const cv::Mat& patch, const cv::Mat& mask) const;
  const Blurred& matchingBlur(const Scale& scale, const cv::Mat& warped) const;

  AnchorSpec spec_;
  TemplateParams params_;
  cv::Size reference_size_;
  std::vector<cv::Point2d> support_;
  std::vector<cv::Point2d> quad_;
  std::vector<Scale> scales_;                  // finest first
  std::vector<cv::Point2f> corners_;           // reference pixels
  std::vector<cv::Point2f> keypoint_positions_;
  cv::Mat descriptors_;
};

}  // namespace lapar
