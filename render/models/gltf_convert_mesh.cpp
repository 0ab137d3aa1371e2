// Meshes: attributes, morph targets and indices of every primitive, normalised to indexed
// point, line or triangle lists.
#include <algorithm>

#include "render/models/tiny_gltf_include.h"

#include "render/models/gltf_convert.h"

namespace lapar::gltf {
namespace {

template <typename Vec>
std::vector<Vec> toVectors(const std::vector<float>& values, int width) {
  std::vector<Vec> out(values.size() / width);
  for (size_t i = 0; i < out.size(); ++i)
    for (int c = 0; c < std::min(width, static_cast<int>(Vec::channels)); ++c) out[i][c] = values[i * width + c];
  return out;
}

// Strips, fans and loops as plain lists.
std::vector<uint32_t> unroll(const std::vector<uint32_t>& in, int mode) {
  std::vector<uint32_t> out;
  switch (mode) {
    case TINYGLTF_MODE_LINE_STRIP:
    case TINYGLTF_MODE_LINE_LOOP:
      for (size_t i = 1; i < in.size(); ++i) out.insert(out.end(), {in[i - 1], in[i]});
      if (mode == TINYGLTF_MODE_LINE_LOOP && in.size() > 2) out.insert(out.end(), {in.back(), in[0]});
      return out;
    case TINYGLTF_MODE_TRIANGLE_STRIP:
      for (size_t i = 2; i < in.size(); ++i)
        if (i % 2 == 0) out.insert(out.end(), {in[i - 2], in[i - 1], in[i]});
        else out.insert(out.end(), {in[i - 1], in[i - 2], in[i]});  // keep the winding
      return out;
    case TINYGLTF_MODE_TRIANGLE_FAN:
      for (size_t i = 2; i < in.size(); ++i) out.insert(out.end(), {in[0], in[i - 1], in[i]});
      return out;
    case TINYGLTF_MODE_LINE: out = in; out.resize(in.size() / 2 * 2); return out;
    case TINYGLTF_MODE_TRIANGLES: out = in; out.resize(in.size() / 3 * 3); return out;
    default: return in;
  }
}

PrimitiveMode modeOf(int mode) {
  if (mode == TINYGLTF_MODE_POINTS) return PrimitiveMode::kPoints;
  if (mode >= TINYGLTF_MODE_LINE && mode <= TINYGLTF_MODE_LINE_STRIP) return PrimitiveMode::kLines;
  return PrimitiveMode::kTriangles;
}

}  // namespace

void Converter::meshes(ModelAsset& out) {
  for (size_t m = 0; m < model_.meshes.size(); ++m) {
    const tinygltf::Mesh& mesh = model_.meshes[m];
    const std::string path = "/meshes/" + std::to_string(m);
    ModelMesh result;
    result.name = mesh.name;
    if (mesh.primitives.empty()) reader_.fail(path + "/primitives", "a mesh needs a primitive");
    for (size_t p = 0; p < mesh.primitives.size(); ++p)
      if (mesh.primitives[p].attributes.count("POSITION"))  // the spec allows none: nothing to draw
        result.primitives.push_back(
            primitive(mesh.primitives[p], path + "/primitives/" + std::to_string(p)));
    result.weights.assign(mesh.weights.begin(), mesh.weights.end());
    const size_t target_count = result.primitives.empty() ? 0 : result.primitives[0].targets.size();
    for (const ModelPrimitive& p : result.primitives)
      if (p.targets.size() != target_count)
        reader_.fail(path + "/primitives", "primitives have different morph target counts");
    if (!result.weights.empty() && result.weights.size() != target_count)
      reader_.fail(path + "/weights", std::to_string(result.weights.size()) + " weights for " +
                                          std::to_string(target_count) + " morph targets");
    out.meshes.push_back(std::move(result));
  }
}

ModelPrimitive Converter::primitive(const tinygltf::Primitive& p, const std::string& path) {
  if (p.mode < TINYGLTF_MODE_POINTS || p.mode > TINYGLTF_MODE_TRIANGLE_FAN)
    reader_.fail(path + "/mode", "mode " + std::to_string(p.mode) + "; expected 0..6");
  ModelPrimitive out;
  out.mode = modeOf(p.mode);
  attributes(p, path, out);
  targets(p, path, out);
  indices(p, path, out);
  checkIndex(p.material, model_.materials.size(), path + "/material", "material");
  out.material = p.material;
  return out;
}

void Converter::attributes(const tinygltf::Primitive& p, const std::string& path,
                           ModelPrimitive& out) {
  const std::string at = path + "/attributes/";
  const auto position = p.attributes.find("POSITION");
  if (position == p.attributes.end()) reader_.fail(at + "POSITION", "a primitive needs positions");
  out.positions = toVectors<cv::Vec3f>(
      reader_.floats(position->second, {{TINYGLTF_TYPE_VEC3}, {kFloat}}, at + "POSITION"), 3);
  vertices_ += out.positions.size();
  if (vertices_ > limits_.max_vertices)
    reader_.fail(at + "POSITION", "the model has over " + std::to_string(limits_.max_vertices) +
                                      " vertices, lapar's limit");
  const size_t n = out.positions.size();
  auto read = [&](const std::string& name, const AccessorSpec& spec, auto& field) {
    const auto it = p.attributes.find(name);
    if (it == p.attributes.end()) return;
    int width = 0;
    const std::vector<float> values = reader_.floats(it->second, spec, at + name, &width);
    using Vec = typename std::decay_t<decltype(field)>::value_type;
    field = toVectors<Vec>(values, width);
    if (field.size() != n)
      reader_.fail(at + name, std::to_string(field.size()) + " values for " + std::to_string(n) +
                                  " positions");
  };
  read("NORMAL", {{TINYGLTF_TYPE_VEC3}, {kFloat}}, out.normals);
  read("TANGENT", {{TINYGLTF_TYPE_VEC4}, {kFloat}}, out.tangents);
  for (int set = 0; set < 2; ++set)
    read("TEXCOORD_" + std::to_string(set), {{TINYGLTF_TYPE_VEC2}, {kFloat, kUByte, kUShort}, true},
         out.uv[set]);
  read("COLOR_0", {{TINYGLTF_TYPE_VEC3, TINYGLTF_TYPE_VEC4}, {kFloat, kUByte, kUShort}, true},
       out.colors);
  if (!out.colors.empty() && model_.accessors[p.attributes.at("COLOR_0")].type == TINYGLTF_TYPE_VEC3)
    for (cv::Vec4f& c : out.colors) c[3] = 1.0f;
  read("WEIGHTS_0", {{TINYGLTF_TYPE_VEC4}, {kFloat, kUByte, kUShort}, true}, out.weights);
  const auto joints = p.attributes.find("JOINTS_0");
  if (joints != p.attributes.end()) {
    const std::vector<uint32_t> values =
        reader_.integers(joints->second, {{TINYGLTF_TYPE_VEC4}, {kUByte, kUShort}}, at + "JOINTS_0");
    if (values.size() != n * 4)
      reader_.fail(at + "JOINTS_0", std::to_string(values.size() / 4) + " values for " +
                                        std::to_string(n) + " positions");
    out.joints.resize(n);
    for (size_t i = 0; i < n; ++i)
      for (int c = 0; c < 4; ++c) out.joints[i][c] = static_cast<int>(values[i * 4 + c]);
  }
  out.min = out.max = n ? out.positions[0] : cv::Vec3f();
  for (const cv::Vec3f& v : out.positions)
    for (int c = 0; c < 3; ++c) out.min[c] = std::min(out.min[c], v[c]), out.max[c] = std::max(out.max[c], v[c]);
}

void Converter::targets(const tinygltf::Primitive& p, const std::string& path,
                        ModelPrimitive& out) {
  const AccessorSpec spec{{TINYGLTF_TYPE_VEC3}, {kFloat, kByte, kShort}, true};
  for (size_t t = 0; t < p.targets.size(); ++t) {
    const std::string at = path + "/targets/" + std::to_string(t) + "/";
    MorphTarget target;
    for (const auto& [name, accessor] : p.targets[t]) {
      std::vector<cv::Vec3f>* field = name == "POSITION" ? &target.positions
                                      : name == "NORMAL" ? &target.normals
                                      : name == "TANGENT" ? &target.tangents
                                                          : nullptr;
      if (!field) continue;  // other target attributes are not drawn
      *field = toVectors<cv::Vec3f>(reader_.floats(accessor, spec, at + name), 3);
      if (field->size() != out.vertexCount())
        reader_.fail(at + name, std::to_string(field->size()) + " displacements for " +
                                    std::to_string(out.vertexCount()) + " positions");
    }
    out.targets.push_back(std::move(target));
  }
}

void Converter::indices(const tinygltf::Primitive& p, const std::string& path,
                        ModelPrimitive& out) {
  std::vector<uint32_t> list;
  if (p.indices >= 0) {
    list = reader_.integers(p.indices, {{TINYGLTF_TYPE_SCALAR}, {kUByte, kUShort, kUInt}},
                            path + "/indices");
    for (uint32_t i : list)
      if (i >= out.vertexCount())
        reader_.fail(path + "/indices", "index " + std::to_string(i) + " but the primitive has " +
                                            std::to_string(out.vertexCount()) + " vertices");
  } else {
    list.resize(out.vertexCount());
    for (size_t i = 0; i < list.size(); ++i) list[i] = static_cast<uint32_t>(i);
  }
  out.indices = unroll(list, p.mode);
  indices_ += out.indices.size();
  if (indices_ > limits_.max_indices)
    reader_.fail(path + "/indices", "the model has over " + std::to_string(limits_.max_indices) +
                                        " indices, lapar's limit");
}

}  // namespace lapar::gltf
