#pragma once
// EndoscopeLook: the post-process that makes a clean synthetic rendering look like an
// endoscope's picture: specular glints on the wet plate (before instruments are drawn over
// it), motion blur (the mean of several exposures), radial lens distortion, vignetting and
// sensor noise. Used by `lapar synth`. All randomness comes from (seed, frame), so every frame
// renders the same way twice.
//
// Per output frame, with the Compositor's overlay layer as the source of each layer:
//   beginExposures(n);
//   n times: draw the plate -> wet = addSpecular(compositor.overlay(), view);
//            beginFrame(wet), draw the instruments -> addExposure(wet, compositor.overlay());
//   result = finish(frame_index);
// Every step is one full-frame pass: on llvmpipe each costs milliseconds, so there are few.

#include <memory>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>

#include "lesson/draw/draw_list.h"
#include "render/gl/gl_objects.h"

namespace lapar {

struct EndoscopeLookParams {
  cv::Matx33d camera_matrix = cv::Matx33d::eye();  // OpenCV convention
  double distortion_k1 = 0.0;
  double render_scale = 1.0;  // the scene was drawn for focal length / render_scale
  double vignetting = 0.45;
  double noise_sigma = 2.0;   // 8-bit levels
  double specular = 1.0;
  uint64_t seed = 1;
  Color floor{0.09f, 0.08f, 0.08f, 1};  // shows where the plate does not cover the view
  cv::Mat glint_mask;  // CV_8UC1 over the plate: where the wet surface can glint
};

// Where the plate is at one exposure: glints stay fixed to it while the sheen follows the light
// at the lens.
struct PlateView {
  cv::Matx33d frame_to_plate_uv = cv::Matx33d::eye();  // undistorted pixel -> plate 0..1
  cv::Vec3d plate_normal_camera{0, 0, -1};             // unit, camera frame, towards the camera
};

class EndoscopeLook {
 public:
  EndoscopeLook(int width, int height, const EndoscopeLookParams& params);
  ~EndoscopeLook();

  // The premultiplied plate layer over the floor, with sheen and glints (an internal texture,
  // valid until the next call).
  const gl::Texture& addSpecular(const gl::Texture& plate_layer, const PlateView& view);
  // Motion blur: clears, then each exposure (a premultiplied layer over an opaque picture) is
  // composited and added with weight 1/count.
  void beginExposures(int count);
  void addExposure(const gl::Texture& picture, const gl::Texture& layer);
  // Distortion, vignetting and noise on the mean of the exposures; the final RGBA texture.
  const gl::Texture& finish(int64_t frame_index);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lapar
