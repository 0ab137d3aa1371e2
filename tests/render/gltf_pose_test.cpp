// Posing glTF models (CPU only): TRS composition, LINEAR / STEP / CUBICSPLINE sampling with
// known values, quaternion slerp, node hierarchies, looping, morph weights and joint matrices.
#include <gtest/gtest.h>

#include <cmath>

#include "render/models/gltf_pose.h"

namespace lapar {
namespace {

cv::Vec3f apply(const cv::Matx44f& m, const cv::Vec3f& p) {
  const cv::Vec4f q = m * cv::Vec4f(p[0], p[1], p[2], 1);
  return {q[0], q[1], q[2]};
}

void expectNear(const cv::Vec3f& a, const cv::Vec3f& b, const char* what = "") {
  EXPECT_LT(cv::norm(a - b), 1e-4) << what << ": (" << a[0] << ", " << a[1] << ", " << a[2]
                                   << ") vs (" << b[0] << ", " << b[1] << ", " << b[2] << ")";
}

const float kHalf = std::sqrt(0.5f);

AnimationChannel channel(AnimationPath path, Interpolation interpolation, std::vector<float> times,
                         std::vector<float> values, int width) {
  AnimationChannel c;
  c.node = 0;
  c.path = path;
  c.interpolation = interpolation;
  c.times = std::move(times);
  c.values = std::move(values);
  c.width = width;
  return c;
}

TEST(GltfPose, TrsAppliesScaleThenRotationThenTranslation) {
  // 90 degrees about z: x -> y.
  const cv::Matx44f m = composeTrs({1, 2, 3}, {0, 0, kHalf, kHalf}, {2, 2, 2});
  expectNear(apply(m, {1, 0, 0}), {1, 4, 3});
}

TEST(GltfPose, LinearStepAndHolding) {
  const auto linear = channel(AnimationPath::kTranslation, Interpolation::kLinear, {1, 3},
                              {0, 0, 0, 10, 20, 30}, 3);
  EXPECT_EQ(sampleChannel(linear, 2), (std::vector<float>{5, 10, 15}));
  EXPECT_EQ(sampleChannel(linear, 0), (std::vector<float>{0, 0, 0})) << "before the first key";
  EXPECT_EQ(sampleChannel(linear, 9), (std::vector<float>{10, 20, 30})) << "after the last";
  auto step = linear;
  step.interpolation = Interpolation::kStep;
  EXPECT_EQ(sampleChannel(step, 2.9f), (std::vector<float>{0, 0, 0}));
}

TEST(GltfPose, RotationsSlerpTheShortWay) {
  // Identity to 90 degrees about z, the second key given with the opposite sign.
  const auto rot = channel(AnimationPath::kRotation, Interpolation::kLinear, {0, 1},
                           {0, 0, 0, 1, 0, 0, -kHalf, -kHalf}, 4);
  const std::vector<float> q = sampleChannel(rot, 0.5f);
  const float angle = 2 * std::acos(std::abs(q[3]));
  EXPECT_NEAR(angle, M_PI / 4, 1e-5);
  EXPECT_NEAR(std::hypot(std::hypot(q[0], q[1]), std::hypot(q[2], q[3])), 1.0, 1e-6);
}

TEST(GltfPose, CubicSplineIsHermite) {
  // Keys at 0 and 2 s, values 0 and 1, out-tangent 1/s at the first, in-tangent 0 at the second.
  const auto cubic = channel(AnimationPath::kWeights, Interpolation::kCubicSpline, {0, 2},
                             {9, 0, 1, 0, 1, 9}, 1);
  // u = 0.5: h00 0.5, h10 0.125 (x dt 2 x m0 1), h01 0.5, h11 -0.125 (x m1 0).
  EXPECT_NEAR(sampleChannel(cubic, 1)[0], 0.5 + 0.25, 1e-6);
  EXPECT_NEAR(sampleChannel(cubic, 2)[0], 1.0, 1e-6);
}

ModelAsset twoNodes() {
  ModelAsset m;
  m.nodes.resize(2);
  m.nodes[0].children = {1};
  m.nodes[0].translation = {10, 0, 0};
  m.nodes[1].translation = {0, 5, 0};
  m.roots = {0};
  ModelAnimation a;
  a.channels.push_back(channel(AnimationPath::kTranslation, Interpolation::kLinear, {0, 2},
                               {0, 0, 0, 20, 0, 0}, 3));
  a.duration_s = 2;
  m.animations.push_back(a);
  return m;
}

TEST(GltfPose, HierarchyAndLooping) {
  const ModelAsset m = twoNodes();
  const ModelPose rest = poseModel(m, -1, 0);
  expectNear(apply(rest.world[1], {0, 0, 0}), {10, 5, 0});
  const ModelPose half = poseModel(m, 0, 1.0);
  expectNear(apply(half.world[1], {0, 0, 0}), {10, 5, 0}, "animated parent at 10 after 1 s");
  const ModelPose wrapped = poseModel(m, 0, 2.5);
  expectNear(apply(wrapped.world[0], {0, 0, 0}), {5, 0, 0}, "2.5 s loops to 0.5 s");
  const ModelPose held = poseModel(m, 0, 2.5, false);
  expectNear(apply(held.world[0], {0, 0, 0}), {20, 0, 0});
}

TEST(GltfPose, JointMatricesAndWeights) {
  ModelAsset m = twoNodes();
  m.nodes[1].mesh = 0;
  m.nodes[1].skin = 0;
  m.meshes.resize(1);
  m.meshes[0].weights = {0.25f};
  ModelSkin skin;
  skin.joints = {0};
  skin.inverse_bind = {composeTrs({-10, 0, 0}, {0, 0, 0, 1}, {1, 1, 1})};  // bound at rest
  m.skins.push_back(skin);
  const ModelPose rest = poseModel(m, -1, 0);
  EXPECT_EQ(rest.weights[1], std::vector<float>{0.25f});
  // A skinned vertex ends at world(mesh node) x joint matrix x v: where it was bound at rest,
  // and carried by the joint when the joint moves (here by +5 in x at 1.5 s).
  auto skinned = [&](const ModelPose& pose, const cv::Vec3f& v) {
    return apply(pose.world[1] * jointMatrices(m, pose, 0, 1)[0], v);
  };
  expectNear(skinned(rest, {1, 1, 1}), {1, 1, 1}, "at rest");
  expectNear(skinned(poseModel(m, 0, 1.0), {1, 1, 1}), {1, 1, 1}, "joint back at its bind place");
  expectNear(skinned(poseModel(m, 0, 1.5), {1, 1, 1}), {6, 1, 1}, "joint moved by 5");
}

}  // namespace
}  // namespace lapar
