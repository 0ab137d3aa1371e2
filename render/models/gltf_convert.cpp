// Everything of a glTF model but its meshes: images, textures, materials, the node tree and the
// default scene, skins and animations; and the entry points that parse the file.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>

#include "render/models/tiny_gltf_include.h"

#include "media/error.h"
#include "media/message_text.h"
#include "render/models/gltf_convert.h"

namespace lapar {
namespace gltf {
namespace {


TextureWrap wrapOf(int mode) {
  if (mode == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE) return TextureWrap::kClampToEdge;
  if (mode == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT) return TextureWrap::kMirroredRepeat;
  return TextureWrap::kRepeat;
}

cv::Vec4f vec4(const std::vector<double>& v, cv::Vec4f fallback) {
  if (v.size() != 4) return fallback;
  return {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]),
          static_cast<float>(v[3])};
}

// KHR_texture_transform as a 3x3 uv matrix: translation * rotation * scale.
cv::Matx33f uvTransform(const tinygltf::Value& ext) {
  auto number = [&](const char* key, int i, double fallback) {
    const tinygltf::Value& v = ext.Get(key);
    if (!v.IsArray() || static_cast<int>(v.ArrayLen()) <= i || !v.Get(i).IsNumber()) return fallback;
    return v.Get(i).GetNumberAsDouble();
  };
  const double r = ext.Get("rotation").IsNumber() ? ext.Get("rotation").GetNumberAsDouble() : 0.0;
  const float c = static_cast<float>(std::cos(r)), s = static_cast<float>(std::sin(r));
  const float sx = static_cast<float>(number("scale", 0, 1)), sy = static_cast<float>(number("scale", 1, 1));
  const float tx = static_cast<float>(number("offset", 0, 0)), ty = static_cast<float>(number("offset", 1, 0));
  return cv::Matx33f(c * sx, s * sy, tx, -s * sx, c * sy, ty, 0, 0, 1);
}

}  // namespace

Converter::Converter(const tinygltf::Model& model, const std::string& file,
                     const ModelLimits& limits)
    : model_(model), file_(file), limits_(limits),
      reader_(model, file, std::max(limits.max_vertices, limits.max_indices)) {}

void Converter::checkIndex(int index, size_t size, const std::string& path,
                           const char* what) const {
  if (index >= 0 && static_cast<size_t>(index) >= size)
    reader_.fail(path, std::string(what) + " " + std::to_string(index) +
                           " does not exist (the file has " + std::to_string(size) + ")");
}

ModelAsset Converter::run() {
  ModelAsset out;
  images(out);
  textures(out);
  materials(out);
  meshes(out);
  nodes(out);
  skins(out);
  checkTree(out);
  scene(out);
  animations(out);
  return out;
}

void Converter::images(ModelAsset& out) {
  for (size_t i = 0; i < model_.images.size(); ++i) {
    const tinygltf::Image& image = model_.images[i];
    const std::string path = "/images/" + std::to_string(i);
    const size_t pixels = static_cast<size_t>(std::max(image.width, 0)) * std::max(image.height, 0);
    if (pixels == 0) reader_.fail(path, "the image has no pixels");
    if (pixels > limits_.max_image_pixels)
      reader_.fail(path, sizeText(image.width, image.height) +
                             " pixels; lapar's limit is " + std::to_string(limits_.max_image_pixels));
    const int comp = image.component, bytes = image.bits / 8;
    if (comp < 1 || comp > 4 || (bytes != 1 && bytes != 2) ||
        image.image.size() != pixels * comp * bytes)
      reader_.fail(path, "undecodable pixel data");
    ModelImage result;
    result.name = image.name.empty() ? image.uri : image.name;
    result.rgba.create(image.height, image.width, CV_8UC4);
    for (size_t p = 0; p < pixels; ++p) {
      uint8_t* px = result.rgba.ptr<uint8_t>() + p * 4;
      for (int c = 0; c < 4; ++c) {
        // Grey images spread to RGB; a missing alpha is opaque.
        const int src = comp >= 3 ? c : (c < 3 ? 0 : 1);
        if (c == 3 && (comp == 1 || comp == 3)) { px[3] = 255; continue; }
        const size_t at = (p * comp + src) * bytes + (bytes - 1);  // 16-bit: the high byte
        px[c] = image.image[at];
      }
    }
    out.images.push_back(std::move(result));
  }
}

void Converter::textures(ModelAsset& out) {
  for (size_t t = 0; t < model_.textures.size(); ++t) {
    const tinygltf::Texture& texture = model_.textures[t];
    const std::string path = "/textures/" + std::to_string(t);
    checkIndex(texture.source, model_.images.size(), path + "/source", "image");
    checkIndex(texture.sampler, model_.samplers.size(), path + "/sampler", "sampler");
    ModelTexture result;
    result.image = texture.source;
    if (texture.sampler >= 0) {
      const tinygltf::Sampler& s = model_.samplers[texture.sampler];
      result.linear_mag = s.magFilter != TINYGLTF_TEXTURE_FILTER_NEAREST;
      result.mipmaps = s.minFilter < 0 || (s.minFilter != TINYGLTF_TEXTURE_FILTER_NEAREST &&
                                           s.minFilter != TINYGLTF_TEXTURE_FILTER_LINEAR);
      result.wrap_s = wrapOf(s.wrapS);
      result.wrap_t = wrapOf(s.wrapT);
    }
    out.textures.push_back(result);
  }
}

TextureSlot Converter::slot(const tinygltf::TextureInfo& info, const std::string& path) const {
  TextureSlot s;
  if (info.index < 0) return s;
  checkIndex(info.index, model_.textures.size(), path + "/index", "texture");
  s.texture = info.index;
  s.uv_set = info.texCoord;
  const auto ext = info.extensions.find("KHR_texture_transform");
  if (ext != info.extensions.end()) {
    s.uv_transform = uvTransform(ext->second);
    if (ext->second.Get("texCoord").IsInt()) s.uv_set = ext->second.Get("texCoord").GetNumberAsInt();
  }
  if (s.uv_set < 0) reader_.fail(path + "/texCoord", "a negative TEXCOORD set");
  if (s.uv_set > 1) s.texture = -1;  // lapar reads TEXCOORD_0 and _1: drawn untextured
  return s;
}

void Converter::materials(ModelAsset& out) {
  for (size_t m = 0; m < model_.materials.size(); ++m) {
    const tinygltf::Material& mat = model_.materials[m];
    const std::string path = "/materials/" + std::to_string(m);
    const std::string pbr = path + "/pbrMetallicRoughness";
    ModelMaterial r;
    r.name = mat.name;
    r.base_color = vec4(mat.pbrMetallicRoughness.baseColorFactor, r.base_color);
    r.base_color_texture = slot(mat.pbrMetallicRoughness.baseColorTexture, pbr + "/baseColorTexture");
    r.metallic = static_cast<float>(mat.pbrMetallicRoughness.metallicFactor);
    r.roughness = static_cast<float>(mat.pbrMetallicRoughness.roughnessFactor);
    r.metallic_roughness_texture =
        slot(mat.pbrMetallicRoughness.metallicRoughnessTexture, pbr + "/metallicRoughnessTexture");
    tinygltf::TextureInfo normal, occlusion;
    normal.index = mat.normalTexture.index, normal.texCoord = mat.normalTexture.texCoord;
    normal.extensions = mat.normalTexture.extensions;
    occlusion.index = mat.occlusionTexture.index, occlusion.texCoord = mat.occlusionTexture.texCoord;
    occlusion.extensions = mat.occlusionTexture.extensions;
    r.normal_texture = slot(normal, path + "/normalTexture");
    r.normal_texture.scale = static_cast<float>(mat.normalTexture.scale);
    r.occlusion_texture = slot(occlusion, path + "/occlusionTexture");
    r.occlusion_texture.scale = static_cast<float>(mat.occlusionTexture.strength);
    if (mat.emissiveFactor.size() == 3)
      r.emissive = cv::Vec3f(static_cast<float>(mat.emissiveFactor[0]),
                             static_cast<float>(mat.emissiveFactor[1]),
                             static_cast<float>(mat.emissiveFactor[2]));
    r.emissive_texture = slot(mat.emissiveTexture, path + "/emissiveTexture");
    if (mat.alphaMode == "MASK") r.alpha_mode = AlphaMode::kMask;
    else if (mat.alphaMode == "BLEND") r.alpha_mode = AlphaMode::kBlend;
    else if (mat.alphaMode != "OPAQUE" && !mat.alphaMode.empty())
      reader_.fail(path + "/alphaMode", "\"" + mat.alphaMode + "\"; expected OPAQUE, MASK or BLEND");
    r.alpha_cutoff = static_cast<float>(mat.alphaCutoff);
    r.double_sided = mat.doubleSided;
    r.unlit = mat.extensions.count("KHR_materials_unlit") > 0;
    out.materials.push_back(r);
  }
}

void Converter::nodes(ModelAsset& out) {
  for (size_t n = 0; n < model_.nodes.size(); ++n) {
    const tinygltf::Node& node = model_.nodes[n];
    const std::string path = "/nodes/" + std::to_string(n);
    checkIndex(node.mesh, model_.meshes.size(), path + "/mesh", "mesh");
    checkIndex(node.skin, model_.skins.size(), path + "/skin", "skin");
    ModelNode r;
    r.name = node.name;
    r.mesh = node.mesh;
    r.skin = node.skin;
    for (size_t c = 0; c < node.children.size(); ++c) {
      const int child = node.children[c];
      if (child < 0) reader_.fail(path + "/children/" + std::to_string(c), "a negative node index");
      checkIndex(child, model_.nodes.size(), path + "/children/" + std::to_string(c), "node");
      r.children.push_back(child);
    }
    if (node.matrix.size() == 16) {
      cv::Matx44f m;
      for (int i = 0; i < 16; ++i) m(i % 4, i / 4) = static_cast<float>(node.matrix[i]);  // column-major
      r.matrix = m;
    }
    if (node.translation.size() == 3)
      r.translation = cv::Vec3f(static_cast<float>(node.translation[0]),
                                static_cast<float>(node.translation[1]),
                                static_cast<float>(node.translation[2]));
    if (node.scale.size() == 3)
      r.scale = cv::Vec3f(static_cast<float>(node.scale[0]), static_cast<float>(node.scale[1]),
                          static_cast<float>(node.scale[2]));
    if (node.rotation.size() == 4) {
      r.rotation = vec4(node.rotation, r.rotation);
      const double length = cv::norm(r.rotation);
      if (!(length > 1e-6)) reader_.fail(path + "/rotation", "not a rotation (zero quaternion)");
      r.rotation *= static_cast<float>(1.0 / length);
    }
    r.weights.assign(node.weights.begin(), node.weights.end());
    out.nodes.push_back(std::move(r));
  }
}

// Each node has at most one parent and no node is its own ancestor: drawing walks the tree.
void Converter::checkTree(const ModelAsset& out) {
  std::vector<int> parent(out.nodes.size(), -1);
  for (size_t n = 0; n < out.nodes.size(); ++n)
    for (int child : out.nodes[n].children) {
      if (parent[child] >= 0 || child == static_cast<int>(n))
        reader_.fail("/nodes/" + std::to_string(n) + "/children",
                     "node " + std::to_string(child) + " has two parents or is its own child");
      parent[child] = static_cast<int>(n);
    }
  for (size_t n = 0; n < out.nodes.size(); ++n) {
    size_t steps = 0;
    for (int p = parent[n]; p >= 0; p = parent[p])
      if (++steps > out.nodes.size())
        reader_.fail("/nodes/" + std::to_string(n), "the node tree has a cycle through this node");
  }
}

void Converter::scene(ModelAsset& out) {
  if (model_.scenes.empty()) {
    // No scene: every parentless node is drawn.
    std::vector<bool> is_child(out.nodes.size(), false);
    for (const ModelNode& n : out.nodes)
      for (int c : n.children) is_child[c] = true;
    for (size_t n = 0; n < out.nodes.size(); ++n)
      if (!is_child[n]) out.roots.push_back(static_cast<int>(n));
    return;
  }
  const int index = model_.defaultScene >= 0 ? model_.defaultScene : 0;
  checkIndex(index, model_.scenes.size(), "/scene", "scene");
  const std::vector<int>& roots = model_.scenes[index].nodes;
  for (size_t r = 0; r < roots.size(); ++r) {
    const std::string path = "/scenes/" + std::to_string(index) + "/nodes/" + std::to_string(r);
    if (roots[r] < 0) reader_.fail(path, "a negative node index");
    checkIndex(roots[r], out.nodes.size(), path, "node");
    out.roots.push_back(roots[r]);
  }
}

void Converter::skins(ModelAsset& out) {
  for (size_t s = 0; s < model_.skins.size(); ++s) {
    const tinygltf::Skin& skin = model_.skins[s];
    const std::string path = "/skins/" + std::to_string(s);
    ModelSkin r;
    r.name = skin.name;
    for (size_t j = 0; j < skin.joints.size(); ++j) {
      if (skin.joints[j] < 0) reader_.fail(path + "/joints/" + std::to_string(j), "a negative node index");
      checkIndex(skin.joints[j], model_.nodes.size(), path + "/joints/" + std::to_string(j), "node");
      r.joints.push_back(skin.joints[j]);
    }
    r.inverse_bind.assign(r.joints.size(), cv::Matx44f::eye());
    if (skin.inverseBindMatrices >= 0) {
      const std::vector<float> m = reader_.floats(
          skin.inverseBindMatrices, {{TINYGLTF_TYPE_MAT4}, {kFloat}}, path + "/inverseBindMatrices");
      if (m.size() < r.joints.size() * 16)
        reader_.fail(path + "/inverseBindMatrices", std::to_string(m.size() / 16) +
                                                        " matrices for " +
                                                        std::to_string(r.joints.size()) + " joints");
      for (size_t j = 0; j < r.joints.size(); ++j)
        for (int i = 0; i < 16; ++i) r.inverse_bind[j](i % 4, i / 4) = m[j * 16 + i];
    }
    out.skins.push_back(std::move(r));
  }
}

void Converter::animations(ModelAsset& out) {
  for (size_t a = 0; a < model_.animations.size(); ++a) {
    const tinygltf::Animation& animation = model_.animations[a];
    const std::string path = "/animations/" + std::to_string(a);
    ModelAnimation r;
    r.name = animation.name;
    for (size_t c = 0; c < animation.channels.size(); ++c) {
      const tinygltf::AnimationChannel& channel = animation.channels[c];
      const std::string at = path + "/channels/" + std::to_string(c);
      if (channel.target_node < 0) continue;  // the spec allows channels without a node
      checkIndex(channel.target_node, out.nodes.size(), at + "/target/node", "node");
      checkIndex(channel.sampler, animation.samplers.size(), at + "/sampler", "sampler");
      if (channel.sampler < 0) reader_.fail(at + "/sampler", "a channel needs a sampler");
      const tinygltf::AnimationSampler& sampler = animation.samplers[channel.sampler];
      const std::string sp = path + "/samplers/" + std::to_string(channel.sampler);
      AnimationChannel ch;
      ch.node = channel.target_node;
      const std::string& p = channel.target_path;
      if (p == "translation") ch.path = AnimationPath::kTranslation;
      else if (p == "rotation") ch.path = AnimationPath::kRotation, ch.width = 4;
      else if (p == "scale") ch.path = AnimationPath::kScale;
      else if (p == "weights") ch.path = AnimationPath::kWeights;
      else reader_.fail(at + "/target/path", "\"" + p + "\"; expected translation, rotation, scale or weights");
      if (sampler.interpolation == "STEP") ch.interpolation = Interpolation::kStep;
      else if (sampler.interpolation == "CUBICSPLINE") ch.interpolation = Interpolation::kCubicSpline;
      else if (sampler.interpolation != "LINEAR" && !sampler.interpolation.empty())
        reader_.fail(sp + "/interpolation", "\"" + sampler.interpolation + "\"; expected LINEAR, STEP or CUBICSPLINE");
      ch.times = reader_.floats(sampler.input, {{TINYGLTF_TYPE_SCALAR}, {kFloat}}, sp + "/input");
      if (ch.times.empty()) reader_.fail(sp + "/input", "an animation sampler needs key times");
      for (size_t k = 1; k < ch.times.size(); ++k)
        if (ch.times[k] < ch.times[k - 1])
          reader_.fail(sp + "/input", "key times decrease at key " + std::to_string(k));
      channelValues(ch, sampler, sp, out);
      r.duration_s = std::max(r.duration_s, ch.times.back());
      r.channels.push_back(std::move(ch));
    }
    out.animations.push_back(std::move(r));
  }
}

// An output accessor of the channel's width per key (three per key for cubic splines).
void Converter::channelValues(AnimationChannel& ch, const tinygltf::AnimationSampler& sampler,
                              const std::string& sp, const ModelAsset& out) {
  if (ch.path == AnimationPath::kWeights) {
    const ModelNode& node = out.nodes[ch.node];
    ch.width = node.mesh >= 0 && !out.meshes[node.mesh].primitives.empty()
                   ? static_cast<int>(out.meshes[node.mesh].primitives[0].targets.size())
                   : 0;
    if (ch.width == 0) reader_.fail(sp, "morph weights animated on a node without morph targets");
  }
  const bool rotation = ch.path == AnimationPath::kRotation;
  const int type = ch.path == AnimationPath::kWeights ? TINYGLTF_TYPE_SCALAR
                   : rotation                        ? TINYGLTF_TYPE_VEC4
                                                     : TINYGLTF_TYPE_VEC3;
  const AccessorSpec spec =
      rotation || ch.path == AnimationPath::kWeights
          ? AccessorSpec{{type}, {kFloat, TINYGLTF_COMPONENT_TYPE_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                                  TINYGLTF_COMPONENT_TYPE_SHORT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT}, true}
          : AccessorSpec{{type}, {kFloat}};
  ch.values = reader_.floats(sampler.output, spec, sp + "/output");
  const size_t per_key = static_cast<size_t>(ch.width) *
                         (ch.interpolation == Interpolation::kCubicSpline ? 3 : 1);
  if (ch.values.size() != ch.times.size() * per_key)
    reader_.fail(sp + "/output", std::to_string(ch.values.size()) + " values for " +
                                     std::to_string(ch.times.size()) + " keys of " +
                                     std::to_string(per_key));
}

}  // namespace gltf

namespace {

// tinygltf's file access, confined to the model's folder: no absolute paths, no "..", no
// links out, no shell expansion.
struct FileAccess {
  std::filesystem::path folder;  // empty: no external files at all
  std::string refused;           // why the last read was refused
};

bool insideFolder(const FileAccess& access, const std::string& file) {
  if (access.folder.empty()) return false;
  std::error_code ec;
  const auto root = std::filesystem::weakly_canonical(access.folder, ec);
  const auto target = std::filesystem::weakly_canonical(file, ec);
  if (ec) return false;
  const auto rel = target.lexically_relative(root);
  return !rel.empty() && *rel.begin() != "..";
}

bool fileExists(const std::string& file, void* user) {
  FileAccess& access = *static_cast<FileAccess*>(user);
  if (!insideFolder(access, file)) {
    access.refused = file;
    return false;
  }
  return std::filesystem::is_regular_file(file);
}

std::string expandPath(const std::string& path, void*) { return path; }

bool readFile(std::vector<unsigned char>* out, std::string* err, const std::string& file, void* user) {
  FileAccess& access = *static_cast<FileAccess*>(user);
  if (!insideFolder(access, file)) {
    if (err) *err += "\"" + file + "\" is outside the model's folder; ";
    return false;
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    if (err) *err += "cannot read \"" + file + "\"; ";
    return false;
  }
  out->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return true;
}

bool writeFile(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "lapar does not write glTF; ";
  return false;
}

// tinygltf's messages: one per line, some with trailing newlines.
std::string oneLine(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

// What a glTF 2.0 reader may read: version 2.x with minVersion at most 2.0, and no required
// extension lapar does not implement.
void checkCompatibility(const tinygltf::Model& model, const std::string& name) {
  const std::string& version = model.asset.version;
  if (version.rfind("2.", 0) != 0)
    throw Error(name + ": /asset/version: \"" + version + "\"; lapar reads glTF 2.x");
  const std::string& min = model.asset.minVersion;
  if (!min.empty() && min != "2.0")
    throw Error(name + ": /asset/minVersion: \"" + min + "\"; lapar is a glTF 2.0 reader");
  for (size_t i = 0; i < model.extensionsRequired.size(); ++i) {
    const std::string& e = model.extensionsRequired[i];
    if (e != "KHR_materials_unlit" && e != "KHR_texture_transform")
      throw Error(name + ": /extensionsRequired/" + std::to_string(i) + ": \"" + e +
                  "\" is required to draw this model and lapar does not support it");
  }
}

}  // namespace

size_t ModelAsset::triangleCount() const {
  size_t n = 0;
  for (const ModelMesh& m : meshes)
    for (const ModelPrimitive& p : m.primitives)
      if (p.mode == PrimitiveMode::kTriangles) n += p.indices.size() / 3;
  return n;
}

ModelAsset parseModel(const std::string& bytes, const std::string& name,
                      const std::filesystem::path& folder, const ModelLimits& limits) {
  FileAccess access{folder, {}};
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks({&fileExists, &expandPath, &readFile, &writeFile, &access});
  tinygltf::Model model;
  std::string err, warn;
  const bool binary = bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0;
  const std::string base = folder.empty() ? std::string() : folder.string();
  const bool ok =
      binary ? loader.LoadBinaryFromMemory(&model, &err, &warn,
                                           reinterpret_cast<const unsigned char*>(bytes.data()),
                                           static_cast<unsigned int>(bytes.size()), base)
             : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(),
                                          static_cast<unsigned int>(bytes.size()), base);
  if (!ok && !access.refused.empty())
    throw Error(name + ": \"" + access.refused +
                "\" is outside the model's folder (its files must sit beside it)");
  if (!ok) throw Error(name + ": " + (err.empty() ? "not a glTF 2.0 file" : oneLine(err)));
  checkCompatibility(model, name);
  ModelAsset asset = gltf::Converter(model, name, limits).run();
  return asset;
}

ModelAsset loadModel(const std::filesystem::path& path, const ModelLimits& limits) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error(path.string() + ": " +
                (std::filesystem::exists(path, ec) ? "not a file" : "no such file"));
  std::ifstream in(path, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  if (!in) throw Error(path.string() + ": cannot read the file");
  const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : ".";
  ModelAsset asset = parseModel(bytes.str(), path.string(), folder, limits);
  asset.file = path;
  return asset;
}

}  // namespace lapar
