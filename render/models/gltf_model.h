#pragma once
// ModelAsset: a glTF 2.0 model (.gltf with its .bin and images, embedded data: URIs, or .glb)
// read through tinygltf and checked before anything draws it: every index is in range, every
// accessor stays inside its buffer, attribute types are the spec's, node trees have no cycles.
// A bad file is a lapar::Error naming the file, the JSON path and what is wrong
//   "needle.gltf: /meshes/0/primitives/1/indices: index 4113 but the primitive has 4096 vertices"
// never a crash. The result is plain CPU data (no GL): render/ uploads it, tests read it.
//
// Geometry is normalised for drawing: every primitive is an indexed triangle list (strips and
// fans are unrolled; points and lines are kept as such), normalized integer attributes are
// floats, and sparse accessors are applied.

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>

namespace lapar {

enum class AlphaMode { kOpaque, kMask, kBlend };

// A material's texture slot (KHR_texture_transform folded into `uv_transform`).
struct TextureSlot {
  int texture = -1;  // into ModelAsset::textures; -1: none
  int uv_set = 0;    // TEXCOORD_n
  cv::Matx33f uv_transform = cv::Matx33f::eye();
  float scale = 1.0f;  // normalTexture.scale or occlusionTexture.strength
};

struct ModelMaterial {
  std::string name;
  cv::Vec4f base_color{1, 1, 1, 1};  // linear RGBA
  TextureSlot base_color_texture;    // sRGB
  float metallic = 1.0f;
  float roughness = 1.0f;
  TextureSlot metallic_roughness_texture;  // B metallic, G roughness
  TextureSlot normal_texture;
  TextureSlot occlusion_texture;
  cv::Vec3f emissive{0, 0, 0};
  TextureSlot emissive_texture;  // sRGB
  AlphaMode alpha_mode = AlphaMode::kOpaque;
  float alpha_cutoff = 0.5f;
  bool double_sided = false;
  bool unlit = false;  // KHR_materials_unlit
};

enum class TextureWrap { kRepeat, kClampToEdge, kMirroredRepeat };

struct ModelTexture {
  int image = -1;  // into ModelAsset::images; -1: none (the slot samples white)
  bool linear_mag = true;
  bool mipmaps = true;  // the sampler's minification filter uses mip levels
  TextureWrap wrap_s = TextureWrap::kRepeat;
  TextureWrap wrap_t = TextureWrap::kRepeat;
};

struct ModelImage {
  std::string name;
  cv::Mat rgba;  // CV_8UC4
};

enum class PrimitiveMode { kPoints, kLines, kTriangles };

struct MorphTarget {
  std::vector<cv::Vec3f> positions;  // displacements; empty or one per vertex
  std::vector<cv::Vec3f> normals;
  std::vector<cv::Vec3f> tangents;
};

struct ModelPrimitive {
  PrimitiveMode mode = PrimitiveMode::kTriangles;
  std::vector<cv::Vec3f> positions;
  std::vector<cv::Vec3f> normals;   // empty: flat normals are the renderer's job
  std::vector<cv::Vec4f> tangents;  // xyz, w = handedness
  std::array<std::vector<cv::Vec2f>, 2> uv;
  std::vector<cv::Vec4f> colors;    // COLOR_0 as RGBA
  std::vector<cv::Vec4i> joints;    // JOINTS_0
  std::vector<cv::Vec4f> weights;   // WEIGHTS_0
  std::vector<uint32_t> indices;    // always set: lines as pairs, triangles as triples
  std::vector<MorphTarget> targets;
  int material = -1;  // -1: the spec's default material
  cv::Vec3f min{0, 0, 0}, max{0, 0, 0};

  size_t vertexCount() const { return positions.size(); }
};

struct ModelMesh {
  std::string name;
  std::vector<ModelPrimitive> primitives;
  std::vector<float> weights;  // default morph weights
};

struct ModelNode {
  std::string name;
  int mesh = -1;
  int skin = -1;
  std::vector<int> children;
  cv::Vec3f translation{0, 0, 0};
  cv::Vec4f rotation{0, 0, 0, 1};  // quaternion x, y, z, w
  cv::Vec3f scale{1, 1, 1};
  std::optional<cv::Matx44f> matrix;  // given instead of TRS (then not animated)
  std::vector<float> weights;         // morph weights overriding the mesh's
};

struct ModelSkin {
  std::string name;
  std::vector<int> joints;                // nodes
  std::vector<cv::Matx44f> inverse_bind;  // one per joint (identity when absent)
};

enum class AnimationPath { kTranslation, kRotation, kScale, kWeights };
enum class Interpolation { kLinear, kStep, kCubicSpline };

struct AnimationChannel {
  int node = -1;
  AnimationPath path = AnimationPath::kTranslation;
  Interpolation interpolation = Interpolation::kLinear;
  std::vector<float> times;   // seconds, non-decreasing
  std::vector<float> values;  // per key: `width` floats (x3 for cubic spline: in, value, out)
  int width = 3;              // 3, 4 (rotation) or the morph target count (weights)
};

struct ModelAnimation {
  std::string name;
  std::vector<AnimationChannel> channels;
  float duration_s = 0;
};

struct ModelAsset {
  std::filesystem::path file;
  std::vector<ModelNode> nodes;
  std::vector<int> roots;  // the default scene's root nodes
  std::vector<ModelMesh> meshes;
  std::vector<ModelMaterial> materials;
  std::vector<ModelTexture> textures;
  std::vector<ModelImage> images;
  std::vector<ModelSkin> skins;
  std::vector<ModelAnimation> animations;

  size_t triangleCount() const;
};

struct ModelLimits {
  // Refuses files that would need more than this (a "huge count" must not exhaust memory).
  size_t max_vertices = 20'000'000;
  size_t max_indices = 60'000'000;
  size_t max_image_pixels = 64 * 1024 * 1024;
};

// Reads a .gltf (external files must stay in its folder) or .glb. Throws lapar::Error.
ModelAsset loadModel(const std::filesystem::path& path, const ModelLimits& limits = {});
// The same from bytes in memory (`name` in messages; external URIs resolved against
// `folder`, which may be empty to allow none). For tests and fuzzing.
ModelAsset parseModel(const std::string& bytes, const std::string& name,
                      const std::filesystem::path& folder, const ModelLimits& limits = {});

}  // namespace lapar
