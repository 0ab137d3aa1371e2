#pragma once
// Internal to render/gltf_*.cpp: turns a parsed tinygltf::Model into a checked ModelAsset.

#include <string>

#include "render/models/gltf_accessor.h"
#include "render/models/gltf_model.h"

namespace tinygltf {
class Model;
struct Primitive;
struct TextureInfo;
struct AnimationSampler;
}  // namespace tinygltf

namespace lapar::gltf {

class Converter {
 public:
  Converter(const tinygltf::Model& model, const std::string& file, const ModelLimits& limits);
  ModelAsset run();

 private:
  // gltf_convert_mesh.cpp
  void meshes(ModelAsset& out);
  ModelPrimitive primitive(const tinygltf::Primitive& p, const std::string& path);
  void attributes(const tinygltf::Primitive& p, const std::string& path, ModelPrimitive& out);
  void targets(const tinygltf::Primitive& p, const std::string& path, ModelPrimitive& out);
  void indices(const tinygltf::Primitive& p, const std::string& path, ModelPrimitive& out);
  // gltf_convert.cpp
  void images(ModelAsset& out);
  void textures(ModelAsset& out);
  void materials(ModelAsset& out);
  TextureSlot slot(const tinygltf::TextureInfo& info, const std::string& path) const;
  void nodes(ModelAsset& out);
  void checkTree(const ModelAsset& out);
  void scene(ModelAsset& out);
  void skins(ModelAsset& out);
  void animations(ModelAsset& out);
  void channelValues(AnimationChannel& ch, const tinygltf::AnimationSampler& sampler,
                     const std::string& sampler_path, const ModelAsset& out);
  void checkIndex(int index, size_t size, const std::string& path, const char* what) const;

  const tinygltf::Model& model_;
  std::string file_;
  ModelLimits limits_;
  AccessorReader reader_;
  size_t vertices_ = 0, indices_ = 0;
};

}  // namespace lapar::gltf
