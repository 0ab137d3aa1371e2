#pragma once
// What real endoscopic video does to tissue that a flat warp does not, for bench/eval_anchors'
// tissue-* groups: smooth non-rigid deformation (breathing), saturated specular highlights that
// stay with the endoscope's light while the tissue slides under them (flickering), exposure
// jitter and vignetting from auto-exposure, and motion blur integrated along the camera's
// motion over the shutter time.
//
// Evaluation only: never used by the tests.

#include <functional>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>
#include <opencv2/core/types.hpp>

namespace lapar {

// A displacement field over the texture: the tissue at texture point u0 shows, at time t, at
// the texture point u with u + d(u, t) = u0 (the frame samples the texture at u + d(u, t)).
struct Breathing {
  double amplitude_px = 0;   // texture pixels
  double period_s = 4.0;     // one breath
  double wavelength_px = 420;  // of the spatial field: smooth over an anchor
  cv::Vec4d phase{0.3, 1.1, 2.0, 0.7};

  bool active() const { return amplitude_px > 0; }
  cv::Point2d displacement(const cv::Point2d& u, double t_s) const;
  // Where the tissue at texture point u0 shows at time t (the inverse of the field).
  cv::Point2d shownAt(const cv::Point2d& u0, double t_s) const;
};

// A saturated highlight fixed in frame coordinates (the light travels with the camera).
struct Specular {
  cv::Point2d centre;   // frame pixels
  cv::Size2d axes;      // semi-axes, frame pixels
  double angle_rad = 0;
  double period_s = 1;  // of its flicker
  double phase = 0;
};

// Highlights spread over the frame: per anchor two, near the point it shows on the first frame
// (covering 10-30 % of its area between them, as they flicker), and as many again elsewhere.
std::vector<Specular> makeSpeculars(const std::vector<cv::Point2d>& anchor_points,
                                    double anchor_radius_px, cv::Size frame, uint64_t seed);

// Paints the highlights visible at time t onto a BGR frame (saturated cores, soft rims).
void paintSpeculars(cv::Mat& bgr, const std::vector<Specular>& speculars, double t_s);

// Multiplies a BGR frame by a radial fall-off 1 - strength * (r / r_corner)^2.
void applyVignette(cv::Mat& bgr, double strength);

// The texture seen through `texture_to_frame`, deformed by `breathing` at time t (BGR, frame
// size; beyond the texture the dark floor colour, or with `mirror` the texture mirrored: more
// tissue, as in a body, for camera paths that travel further than the texture reaches).
cv::Mat viewTexture(const cv::Mat& texture, const cv::Matx33d& texture_to_frame,
                    const Breathing& breathing, double t_s, cv::Size frame, bool mirror = false);

// The average of `view(t)` over the shutter [t - shutter/2, t + shutter/2]: as many samples as
// the fastest-moving frame point needs to move about a pixel between samples (at most
// max_samples). `homography_at(t)` gives texture -> frame at time t.
cv::Mat motionBlurred(const std::function<cv::Mat(double)>& view,
                      const std::function<cv::Matx33d(double)>& homography_at, double t_s,
                      double shutter_s, cv::Size frame, int max_samples = 24);

}  // namespace lapar
