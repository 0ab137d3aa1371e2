#pragma once
// Posing a glTF model at a time: its animation sampled (LINEAR with quaternion slerp, STEP,
// CUBICSPLINE Hermite), every node's local and world transform, morph weights, and the joint
// matrices a skinned mesh is drawn with. Plain CPU maths on a ModelAsset (no GL), so it is
// tested on its own and shared by the renderer and the lesson player.

#include <vector>

#include <opencv2/core/matx.hpp>

#include "render/models/gltf_model.h"

namespace lapar {

struct ModelPose {
  std::vector<cv::Matx44f> local;  // per node
  std::vector<cv::Matx44f> world;  // per node: model space
  std::vector<std::vector<float>> weights;  // per node: morph weights (empty: none)
};

// The pose at `time_s` of animation `animation` (-1: the rest pose). Time wraps at the
// animation's duration when `loop`, else holds the last key.
ModelPose poseModel(const ModelAsset& model, int animation, double time_s, bool loop = true);

// Joint matrices of `skin` for a mesh drawn at node `mesh_node`: the transform from the mesh's
// bind space to its own node's space, one per joint.
std::vector<cv::Matx44f> jointMatrices(const ModelAsset& model, const ModelPose& pose, int skin,
                                       int mesh_node);

// One channel's value at `t` (width floats; rotations normalised).
std::vector<float> sampleChannel(const AnimationChannel& channel, float t);

cv::Matx44f composeTrs(const cv::Vec3f& t, const cv::Vec4f& q, const cv::Vec3f& s);

}  // namespace lapar
