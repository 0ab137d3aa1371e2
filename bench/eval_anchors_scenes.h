#pragma once
// Test sequences with exact ground truth for bench/eval_anchors: real textures warped along
// known camera paths (with lighting, blur, noise and synthetic instruments as options), a real
// wide viewpoint change (graf1 -> graf3 with its true homography), and `lapar synth` videos.
// Every frame carries, per anchor, the true reference -> frame homography, how much of the
// region is inside the frame and how much an instrument covers.
//
// Evaluation only: these read ../shared/data and are never used by the tests.

#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>

#include "media/frame.h"
#include "media/frame_source.h"
#include "bench/eval_anchors_tissue.h"
#include "tracking/anchor/anchor_region.h"

namespace lapar {

class SynthScene;

struct AnchorTruth {
  cv::Matx33d h = cv::Matx33d::eye();  // reference -> frame
  double inside = 1.0;                 // fraction of the region inside the frame
  double occluded = 0.0;               // fraction of the region an instrument covers
  bool centre_inside = true;           // the anchor's point is inside the frame
};

struct EvalFrame {
  Frame frame;                      // BGR image
  std::vector<AnchorTruth> truth;   // per anchor
};

class EvalSequence {
 public:
  virtual ~EvalSequence() = default;
  const std::string& name() const { return name_; }
  const std::string& group() const { return group_; }
  const cv::Mat& reference() const { return reference_; }  // BGR
  const std::vector<AnchorSpec>& anchors() const { return anchors_; }
  double fps() const { return fps_; }
  virtual int frameCount() const = 0;
  virtual std::optional<EvalFrame> next() = 0;

 protected:
  std::string name_, group_;
  cv::Mat reference_;
  std::vector<AnchorSpec> anchors_;
  double fps_ = 30.0;
};

// Picks up to `count` well-textured, well-separated point anchors of `radius_px` on an image,
// away from its border and from the non-zero pixels of `exclude` (optional).
std::vector<AnchorSpec> pickAnchors(const cv::Mat& bgr, int count, double radius_px,
                                    double border_px, const cv::Mat& exclude = {});

// Where a virtual camera looks on a flat texture at time t.
struct CameraState {
  cv::Point2d centre;      // texture pixel at the frame's centre
  double zoom = 1.0;       // frame pixels per texture pixel
  double roll_rad = 0.0;
  cv::Vec2d perspective;   // tilt: depth change across the frame (fractions)
};
using CameraPath = std::function<CameraState(double t_s)>;

// Instruments over the frame: polygons in frame pixels, given the time and where each anchor's
// point appears.
using OccluderPath = std::function<std::vector<std::vector<cv::Point2d>>(
    double t_s, const std::vector<cv::Point2d>& anchor_points)>;

struct WarpedOptions {
  std::string name, group;
  cv::Mat texture;                         // BGR
  cv::Size size{1920, 1080};
  double fps = 30.0;
  int frames = 300;
  CameraPath camera;
  std::function<double(double)> gain;        // brightness factor over time (default 1)
  std::function<double(double)> blur_sigma;  // Gaussian blur over time (default 0)
  double noise_sigma = 2.0;                  // sensor noise, 8-bit levels
  bool motion_blur = false;                  // integrated along the motion over half a frame
  bool mirror_texture = false;               // beyond the texture, its mirror image (no floor)
  Breathing breathing;                       // non-rigid deformation of the tissue
  bool speculars = false;                    // highlights fixed to the light, flickering
  std::function<double(double)> vignette;    // radial fall-off strength over time (default 0)
  double exposure_jitter = 0;                // frame-to-frame exposure flicker (fraction)
  OccluderPath occluders;
  int anchors = 4;
  double radius_px = 60;
  uint64_t seed = 1;
};

std::unique_ptr<EvalSequence> makeWarpedSequence(WarpedOptions options);

// The texture shown by `path` at time t: texture -> frame.
cv::Matx33d cameraHomography(const CameraState& c, cv::Size frame);

// A still scene seen from a second viewpoint: reference `first`, then `frames` noisy copies of
// `second`; `first_to_second` is the true homography.
std::unique_ptr<EvalSequence> makeStillSequence(const std::string& name, const std::string& group,
                                                const cv::Mat& first, const cv::Mat& second,
                                                const cv::Matx33d& first_to_second, int frames,
                                                double radius_px);

// A `lapar synth` video with its truth CSV; `scene` rebuilds the same scene for instrument
// masks (same options as the video was made with).
std::unique_ptr<EvalSequence> makeSynthSequence(const std::string& name, const std::string& group,
                                                const std::string& video,
                                                const std::string& truth_csv,
                                                std::shared_ptr<const SynthScene> scene,
                                                int anchors, double radius_px);

// The region of `spec` mapped by h and rasterised against a mask of instruments.
double occludedFraction(const std::vector<cv::Point2d>& outline_in_frame, const cv::Mat& mask);

}  // namespace lapar
