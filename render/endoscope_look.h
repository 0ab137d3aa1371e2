#pragma once
// EndoscopeLook: the post-process that makes a clean synthetic rendering look like an
// endoscope's picture: specular glints on the wet plate (before instruments are drawn over
// it), motion blur (the mean of several exposures), radial lens distortion, vignetting and
// sensor noise. Used by `lapar synth`. All randomness comes from (seed, frame), so every frame
// renders the same way twice.
//
// Per output frame:
//   beginExposures(n);
//   n times: wet = addSpecular(plate_picture, surface); ...draw instruments over wet...;
//            addExposure(picture);
//   result = finish(frame_index);

#include <memory>

#include <opencv2/core/matx.hpp>

#include "render/gl_objects.h"

namespace lapar {

struct EndoscopeLookParams {
  cv::Matx33d camera_matrix = cv::Matx33d::eye();  // OpenCV convention
  double distortion_k1 = 0.0;
  double vignetting = 0.45;
  double noise_sigma = 2.0;   // 8-bit levels
  double specular = 1.0;
  uint64_t seed = 1;
};

// Where the plate is at one exposure, for the glints: they stay fixed to the plate while the
// sheen follows the light at the lens.
struct PlateView {
  cv::Matx33d frame_to_plate_mm = cv::Matx33d::eye();  // undistorted pixel -> plate mm (X, Y)
  cv::Vec3d plate_normal_camera{0, 0, -1};             // unit, camera frame, towards the camera
};

class EndoscopeLook {
 public:
  EndoscopeLook(int width, int height, const EndoscopeLookParams& params);
  ~EndoscopeLook();

  // The plate picture with glints and sheen added (an internal texture, valid until the next
  // call).
  const gl::Texture& addSpecular(const gl::Texture& plate, const PlateView& view);
  // Motion blur: clears, then each exposure is added with weight 1/count.
  void beginExposures(int count);
  void addExposure(const gl::Texture& picture);
  // Distortion, vignetting and noise on the mean of the exposures; the final RGBA texture.
  const gl::Texture& finish(int64_t frame_index);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lapar
