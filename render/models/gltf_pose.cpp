#include "render/models/gltf_pose.h"

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>  // Matx::inv

namespace lapar {
namespace {

cv::Vec4f normalized(cv::Vec4f q) {
  const float n = static_cast<float>(cv::norm(q));
  return n > 0 ? q * (1.0f / n) : cv::Vec4f(0, 0, 0, 1);
}

cv::Vec4f slerp(cv::Vec4f a, cv::Vec4f b, float u) {
  float dot = a.dot(b);
  if (dot < 0) b = -b, dot = -dot;  // the shorter way round
  if (dot > 0.9995f) return normalized(a + (b - a) * u);
  const float theta = std::acos(std::clamp(dot, -1.0f, 1.0f));
  const float s = std::sin(theta);
  return normalized(a * (std::sin((1 - u) * theta) / s) + b * (std::sin(u * theta) / s));
}

struct Keys {
  const AnimationChannel& ch;
  size_t w() const { return static_cast<size_t>(ch.width); }
  bool cubic() const { return ch.interpolation == Interpolation::kCubicSpline; }
  // Per key: [in-tangent, value, out-tangent] for cubic splines, else just the value.
  const float* value(size_t k) const { return &ch.values[cubic() ? (3 * k + 1) * w() : k * w()]; }
  const float* inTangent(size_t k) const { return &ch.values[3 * k * w()]; }
  const float* outTangent(size_t k) const { return &ch.values[(3 * k + 2) * w()]; }
};

std::vector<float> interpolate(const Keys& keys, size_t k, float u, float dt) {
  const size_t w = keys.w();
  std::vector<float> out(w);
  const float* a = keys.value(k);
  const float* b = keys.value(k + 1);
  switch (keys.ch.interpolation) {
    case Interpolation::kStep: std::copy_n(a, w, out.begin()); break;
    case Interpolation::kLinear:
      if (keys.ch.path == AnimationPath::kRotation) {
        const cv::Vec4f q = slerp({a[0], a[1], a[2], a[3]}, {b[0], b[1], b[2], b[3]}, u);
        std::copy_n(q.val, 4, out.begin());
      } else {
        for (size_t c = 0; c < w; ++c) out[c] = a[c] + (b[c] - a[c]) * u;
      }
      break;
    case Interpolation::kCubicSpline: {
      // Hermite basis; the spec's tangents are per second, scaled by the key interval.
      const float u2 = u * u, u3 = u2 * u;
      const float h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u;
      const float h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
      const float* m0 = keys.outTangent(k);
      const float* m1 = keys.inTangent(k + 1);
      for (size_t c = 0; c < w; ++c)
        out[c] = h00 * a[c] + h10 * dt * m0[c] + h01 * b[c] + h11 * dt * m1[c];
      break;
    }
  }
  return out;
}

}  // namespace

std::vector<float> sampleChannel(const AnimationChannel& ch, float t) {
  const Keys keys{ch};
  const size_t n = ch.times.size();
  std::vector<float> out;
  if (t <= ch.times.front() || n == 1) {
    out.assign(keys.value(0), keys.value(0) + keys.w());
  } else if (t >= ch.times.back()) {
    out.assign(keys.value(n - 1), keys.value(n - 1) + keys.w());
  } else {
    const size_t k = static_cast<size_t>(std::upper_bound(ch.times.begin(), ch.times.end(), t) -
                                         ch.times.begin()) - 1;
    const float dt = ch.times[k + 1] - ch.times[k];
    out = interpolate(keys, k, dt > 0 ? (t - ch.times[k]) / dt : 0.0f, dt);
  }
  if (ch.path == AnimationPath::kRotation) {
    const cv::Vec4f q = normalized({out[0], out[1], out[2], out[3]});
    std::copy_n(q.val, 4, out.begin());
  }
  return out;
}

cv::Matx44f composeTrs(const cv::Vec3f& t, const cv::Vec4f& q, const cv::Vec3f& s) {
  const float x = q[0], y = q[1], z = q[2], w = q[3];
  const cv::Matx33f r(1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
                      2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                      2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y));
  cv::Matx44f m = cv::Matx44f::eye();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m(i, j) = r(i, j) * s[j];
    m(i, 3) = t[i];
  }
  return m;
}

ModelPose poseModel(const ModelAsset& model, int animation, double time_s, bool loop) {
  const size_t n = model.nodes.size();
  std::vector<cv::Vec3f> t(n), s(n);
  std::vector<cv::Vec4f> r(n);
  ModelPose pose;
  pose.weights.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const ModelNode& node = model.nodes[i];
    t[i] = node.translation, r[i] = node.rotation, s[i] = node.scale;
    if (!node.weights.empty()) pose.weights[i] = node.weights;
    else if (node.mesh >= 0) pose.weights[i] = model.meshes[node.mesh].weights;
  }
  if (animation >= 0 && animation < static_cast<int>(model.animations.size())) {
    const ModelAnimation& a = model.animations[animation];
    float time = static_cast<float>(std::max(0.0, time_s));
    if (loop && a.duration_s > 0) time = std::fmod(time, a.duration_s);
    for (const AnimationChannel& ch : a.channels) {
      const std::vector<float> v = sampleChannel(ch, time);
      const size_t i = static_cast<size_t>(ch.node);
      switch (ch.path) {
        case AnimationPath::kTranslation: t[i] = {v[0], v[1], v[2]}; break;
        case AnimationPath::kRotation: r[i] = {v[0], v[1], v[2], v[3]}; break;
        case AnimationPath::kScale: s[i] = {v[0], v[1], v[2]}; break;
        case AnimationPath::kWeights: pose.weights[i] = v; break;
      }
    }
  }
  pose.local.resize(n);
  for (size_t i = 0; i < n; ++i)
    pose.local[i] = model.nodes[i].matrix ? *model.nodes[i].matrix : composeTrs(t[i], r[i], s[i]);
  // World transforms down the tree (the loader guarantees one parent at most and no cycles).
  std::vector<int> parent(n, -1);
  for (size_t i = 0; i < n; ++i)
    for (int c : model.nodes[i].children) parent[c] = static_cast<int>(i);
  pose.world.assign(n, cv::Matx44f::eye());
  std::vector<char> done(n, 0);
  for (size_t i = 0; i < n; ++i) {
    std::vector<int> chain;
    for (int k = static_cast<int>(i); k >= 0 && !done[k]; k = parent[k]) chain.push_back(k);
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      const int k = *it;
      pose.world[k] = parent[k] >= 0 ? pose.world[parent[k]] * pose.local[k] : pose.local[k];
      done[k] = 1;
    }
  }
  return pose;
}

std::vector<cv::Matx44f> jointMatrices(const ModelAsset& model, const ModelPose& pose, int skin,
                                       int mesh_node) {
  const ModelSkin& s = model.skins.at(static_cast<size_t>(skin));
  const cv::Matx44f to_mesh = pose.world.at(static_cast<size_t>(mesh_node)).inv();
  std::vector<cv::Matx44f> out;
  out.reserve(s.joints.size());
  for (size_t j = 0; j < s.joints.size(); ++j)
    out.push_back(to_mesh * pose.world[s.joints[j]] * s.inverse_bind[j]);
  return out;
}

}  // namespace lapar
