#pragma once
// Drawing glTF models into the video: GpuModel holds a ModelAsset's meshes and textures on the
// GPU; ModelRenderer draws it posed (render/models/gltf_pose.h) in the camera's frame, projected with
// the output's pinhole intrinsics, depth-tested among 3D items, premultiplied like every
// compositor layer. Metallic-roughness shading with one directional light and a sky/ground
// ambient that reads on endoscopic footage; MASK / BLEND / double-sided / unlit materials;
// skins (up to 64 joints) and morph targets (blended on the CPU when their weights change).
//
// Coordinates: the camera frame is OpenCV's (x right, y down, z forward, the units of the
// model-to-camera transform); pixel (i, j) is centred at (i, j) as everywhere in lapar.

#include <memory>
#include <vector>

#include <opencv2/core/matx.hpp>

#include "lesson/player/model_placement.h"  // intrinsicsFromFov
#include "render/gl/gl_objects.h"
#include "render/models/gltf_model.h"
#include "render/models/gltf_pose.h"

namespace lapar {

struct ModelCamera {
  cv::Matx33d camera_matrix = cv::Matx33d::eye();  // of the output image, pixels
  cv::Size image_size;
  double near_z = 1.0;  // clip distances in the model-to-camera transform's units
  double far_z = 5000.0;
};

struct ModelLight {
  cv::Vec3f towards_light{-0.35f, -0.6f, -0.72f};  // camera frame: from above left, near the lens
  cv::Vec3f color{2.2f, 2.1f, 2.0f};
  cv::Vec3f sky{0.42f, 0.42f, 0.45f};
  cv::Vec3f ground{0.18f, 0.15f, 0.14f};
  float opacity = 1.0f;  // multiplies the whole model (fades)
};

class GpuModel {
 public:
  explicit GpuModel(std::shared_ptr<const ModelAsset> asset);  // needs a current context
  ~GpuModel();
  GpuModel(GpuModel&&) noexcept;
  GpuModel& operator=(GpuModel&&) noexcept;

  const ModelAsset& asset() const { return *asset_; }

 private:
  friend class ModelRenderer;
  struct Primitive;
  struct Impl;
  std::shared_ptr<const ModelAsset> asset_;
  std::unique_ptr<Impl> impl_;
};

class ModelRenderer {
 public:
  ModelRenderer();  // needs a current context
  ~ModelRenderer();

  // Draws into the bound framebuffer, which needs a depth attachment; the caller clears it.
  // Opaque and masked primitives first, then blended ones back to front.
  void draw(GpuModel& model, const ModelPose& pose, const cv::Matx44f& model_to_camera,
            const ModelCamera& camera, const ModelLight& light = {});

  // OpenCV camera frame -> GL clip space for the output's intrinsics.
  static cv::Matx44f projection(const ModelCamera& camera);

 private:
  void drawPrimitive(GpuModel& model, const ModelPose& pose, int node, int mesh, int primitive,
                     const cv::Matx44f& model_to_camera, const cv::Matx44f& projection,
                     const ModelLight& light);
  void bindMaterial(const gl::Program& program, const GpuModel& model, const ModelMaterial& m);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lapar
