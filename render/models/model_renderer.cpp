#include "render/models/model_renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>

#include <opencv2/core.hpp>

#include "media/error.h"
#include "render/gl/gl_check.h"
#include "render/gl/gl_uniforms.h"
#include "render/gl/shader_library.h"

namespace lapar {
namespace {

// Interleaved vertex: position 3, normal 3, uv0 2, uv1 2, colour 4, joints 4, weights 4.
constexpr int kFloatsPerVertex = 22;
constexpr int kMaxJoints = 64;
constexpr int kSlots = 5;  // base colour, metallic-roughness, normal, occlusion, emissive

void put(float* dst, const float* src, int n) { std::copy_n(src, n, dst); }

std::vector<float> interleave(const ModelPrimitive& p, const std::vector<cv::Vec3f>& positions,
                              const std::vector<cv::Vec3f>& normals) {
  const size_t n = p.vertexCount();
  std::vector<float> v(n * kFloatsPerVertex, 0.0f);
  for (size_t i = 0; i < n; ++i) {
    float* d = &v[i * kFloatsPerVertex];
    put(d, positions[i].val, 3);
    if (!normals.empty()) put(d + 3, normals[i].val, 3);
    if (!p.uv[0].empty()) put(d + 6, p.uv[0][i].val, 2);
    if (!p.uv[1].empty()) put(d + 8, p.uv[1][i].val, 2);
    const cv::Vec4f color = p.colors.empty() ? cv::Vec4f(1, 1, 1, 1) : p.colors[i];
    put(d + 10, color.val, 4);
    if (!p.joints.empty())
      for (int c = 0; c < 4; ++c) d[14 + c] = static_cast<float>(p.joints[i][c]);
    if (!p.weights.empty()) put(d + 18, p.weights[i].val, 4);
  }
  return v;
}

GLenum wrapOf(TextureWrap w) {
  switch (w) {
    case TextureWrap::kClampToEdge: return GL_CLAMP_TO_EDGE;
    case TextureWrap::kMirroredRepeat: return GL_MIRRORED_REPEAT;
    default: return GL_REPEAT;
  }
}

gl::Texture onePixel(const cv::Vec4b& rgba) {
  gl::Texture t = gl::Texture::create2D(GL_RGBA8, 1, 1);
  t.upload(GL_RGBA, GL_UNSIGNED_BYTE, rgba.val);
  t.setFilter(GL_NEAREST, GL_NEAREST);
  return t;
}


}  // namespace


struct GpuModel::Primitive {
  gl::VertexArray vao;
  gl::Buffer vertices, indices;
  GLsizei index_count = 0;
  GLenum mode = GL_TRIANGLES;
  std::vector<float> applied_weights;  // morph weights the vertex buffer holds
};

struct GpuModel::Impl {
  std::vector<std::vector<Primitive>> meshes;  // per mesh, per primitive
  std::vector<gl::Texture> textures;           // per glTF texture; colour ones sRGB
  std::vector<bool> srgb;
};

namespace {

// Which textures hold colour (sRGB): base colour and emissive slots.
std::vector<bool> colourTextures(const ModelAsset& a) {
  std::vector<bool> srgb(a.textures.size(), false);
  for (const ModelMaterial& m : a.materials)
    for (const TextureSlot* s : {&m.base_color_texture, &m.emissive_texture})
      if (s->texture >= 0) srgb[s->texture] = true;
  return srgb;
}

gl::Texture uploadTexture(const ModelAsset& a, const ModelTexture& t, bool srgb) {
  const ModelImage* image = t.image >= 0 ? &a.images[t.image] : nullptr;
  if (!image) return onePixel({255, 255, 255, 255});
  const int levels = t.mipmaps ? 1 + static_cast<int>(std::floor(std::log2(
                                         std::max(image->rgba.cols, image->rgba.rows))))
                               : 1;
  gl::Texture tex = gl::Texture::create2D(srgb ? GL_SRGB8_ALPHA8 : GL_RGBA8, image->rgba.cols,
                                          image->rgba.rows, levels);
  tex.upload(GL_RGBA, GL_UNSIGNED_BYTE, image->rgba.data, image->rgba.step[0]);
  if (t.mipmaps) tex.generateMipmap();
  tex.setFilter(t.mipmaps ? GL_LINEAR_MIPMAP_LINEAR : (t.linear_mag ? GL_LINEAR : GL_NEAREST),
                t.linear_mag ? GL_LINEAR : GL_NEAREST);
  tex.setWrap(wrapOf(t.wrap_s), wrapOf(t.wrap_t));
  return tex;
}

void setAttributes() {
  const GLsizei stride = kFloatsPerVertex * sizeof(float);
  const int sizes[7] = {3, 3, 2, 2, 4, 4, 4};
  size_t offset = 0;
  for (int i = 0; i < 7; ++i) {
    glEnableVertexAttribArray(i);
    glVertexAttribPointer(i, sizes[i], GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<void*>(offset * sizeof(float)));
    offset += sizes[i];
  }
}

}  // namespace

GpuModel::GpuModel(std::shared_ptr<const ModelAsset> asset)
    : asset_(std::move(asset)), impl_(std::make_unique<Impl>()) {
  const ModelAsset& a = *asset_;
  impl_->srgb = colourTextures(a);
  for (size_t t = 0; t < a.textures.size(); ++t)
    impl_->textures.push_back(uploadTexture(a, a.textures[t], impl_->srgb[t]));
  for (const ModelMesh& mesh : a.meshes) {
    std::vector<Primitive>& list = impl_->meshes.emplace_back();
    for (const ModelPrimitive& p : mesh.primitives) {
      Primitive g;
      g.vao = gl::VertexArray::create();
      g.vertices = gl::Buffer::create();
      g.indices = gl::Buffer::create();
      g.vao.bind();
      const std::vector<float> v = interleave(p, p.positions, p.normals);
      g.vertices.setData(GL_ARRAY_BUFFER, v.size() * sizeof(float), v.data(),
                         p.targets.empty() ? GL_STATIC_DRAW : GL_DYNAMIC_DRAW);
      setAttributes();
      g.indices.setData(GL_ELEMENT_ARRAY_BUFFER, p.indices.size() * sizeof(uint32_t),
                        p.indices.data(), GL_STATIC_DRAW);
      glBindVertexArray(0);
      g.index_count = static_cast<GLsizei>(p.indices.size());
      g.mode = p.mode == PrimitiveMode::kTriangles ? GL_TRIANGLES
               : p.mode == PrimitiveMode::kLines   ? GL_LINES
                                                   : GL_POINTS;
      g.applied_weights.assign(p.targets.size(), 0.0f);
      list.push_back(std::move(g));
    }
  }
  gl::checkGl("GpuModel upload");
}

GpuModel::~GpuModel() = default;
GpuModel::GpuModel(GpuModel&&) noexcept = default;
GpuModel& GpuModel::operator=(GpuModel&&) noexcept = default;

struct ModelRenderer::Impl {
  std::map<std::string, gl::Program> programs;
  gl::Texture white, flat_normal;

  const gl::Program& program(const ModelMaterial& m, bool normals, bool skinned) {
    auto flag = [](const char* name, bool on) {
      return std::string("#define ") + name + (on ? " 1\n" : " 0\n");
    };
    const std::string defines =
        "#define ALPHA_MODE " + std::to_string(static_cast<int>(m.alpha_mode)) + "\n" +
        flag("UNLIT", m.unlit) + flag("HAS_NORMALS", normals) + flag("SKINNED", skinned) +
        flag("BASE_TEX", m.base_color_texture.texture >= 0) +
        flag("MR_TEX", m.metallic_roughness_texture.texture >= 0) +
        flag("NORMAL_TEX", m.normal_texture.texture >= 0) +
        flag("OCCLUSION_TEX", m.occlusion_texture.texture >= 0) +
        flag("EMISSIVE_TEX", m.emissive_texture.texture >= 0);
    auto it = programs.find(defines);
    if (it == programs.end())
      it = programs.emplace(defines, buildProgram("model.vert.glsl", "model.frag.glsl", defines)).first;
    return it->second;
  }
};

ModelRenderer::ModelRenderer() : impl_(std::make_unique<Impl>()) {
  impl_->white = onePixel({255, 255, 255, 255});
  impl_->flat_normal = onePixel({128, 128, 255, 255});
}

ModelRenderer::~ModelRenderer() = default;

cv::Matx44f ModelRenderer::projection(const ModelCamera& c) {
  const double w = c.image_size.width, h = c.image_size.height;
  const double fx = c.camera_matrix(0, 0), fy = c.camera_matrix(1, 1);
  const double cx = c.camera_matrix(0, 2), cy = c.camera_matrix(1, 2);
  const double n = c.near_z, f = c.far_z;
  // Window x = u + 0.5 for OpenCV pixel u; image row 0 is window row 0 (no flip).
  return cv::Matx44f(static_cast<float>(2 * fx / w), 0, static_cast<float>(2 * (cx + 0.5) / w - 1), 0,
                     0, static_cast<float>(2 * fy / h), static_cast<float>(2 * (cy + 0.5) / h - 1), 0,
                     0, 0, static_cast<float>((f + n) / (f - n)), static_cast<float>(-2 * f * n / (f - n)),
                     0, 0, 1, 0);
}

namespace {

struct DrawCall {
  int node = -1, mesh = -1, primitive = -1;
  float depth = 0;  // camera z of the primitive's centre, for sorting blended ones
  bool blended = false;
};

const ModelMaterial& materialOf(const ModelAsset& a, const ModelPrimitive& p) {
  static const ModelMaterial kDefault;
  return p.material >= 0 ? a.materials[p.material] : kDefault;
}

// Morph targets blended on the CPU, re-uploaded only when the weights change.
void applyMorph(const ModelPrimitive& p, gl::Buffer& buffer, std::vector<float>& applied,
                const std::vector<float>& weights) {
  if (p.targets.empty() || weights == applied) return;
  std::vector<cv::Vec3f> positions = p.positions, normals = p.normals;
  for (size_t t = 0; t < p.targets.size() && t < weights.size(); ++t) {
    const float w = weights[t];
    if (w == 0) continue;
    for (size_t i = 0; i < p.targets[t].positions.size(); ++i) positions[i] += w * p.targets[t].positions[i];
    for (size_t i = 0; i < p.targets[t].normals.size() && !normals.empty(); ++i)
      normals[i] += w * p.targets[t].normals[i];
  }
  const std::vector<float> v = interleave(p, positions, normals);
  buffer.setSubData(GL_ARRAY_BUFFER, 0, v.size() * sizeof(float), v.data());
  applied = weights;
}

}  // namespace

void ModelRenderer::draw(GpuModel& model, const ModelPose& pose, const cv::Matx44f& model_to_camera,
                         const ModelCamera& camera, const ModelLight& light) {
  const ModelAsset& a = model.asset();
  if (pose.world.size() != a.nodes.size()) throw Error("ModelRenderer::draw: pose of another model");
  std::vector<DrawCall> calls;
  for (size_t n = 0; n < a.nodes.size(); ++n) {
    const int mesh = a.nodes[n].mesh;
    if (mesh < 0) continue;
    for (size_t p = 0; p < a.meshes[mesh].primitives.size(); ++p) {
      const ModelPrimitive& prim = a.meshes[mesh].primitives[p];
      const cv::Vec3f centre = 0.5f * (prim.min + prim.max);
      const cv::Vec4f c = model_to_camera * pose.world[n] * cv::Vec4f(centre[0], centre[1], centre[2], 1);
      calls.push_back({static_cast<int>(n), mesh, static_cast<int>(p), c[2],
                       materialOf(a, prim).alpha_mode == AlphaMode::kBlend});
    }
  }
  // Opaque first; blended far to near.
  std::stable_sort(calls.begin(), calls.end(), [](const DrawCall& x, const DrawCall& y) {
    if (x.blended != y.blended) return !x.blended;
    return x.blended && x.depth > y.depth;
  });
  const cv::Matx44f proj = projection(camera);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glEnable(GL_BLEND);
  glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  for (const DrawCall& call : calls) drawPrimitive(model, pose, call.node, call.mesh, call.primitive,
                                                    model_to_camera, proj, light);
  glDepthMask(GL_TRUE);
  glDisable(GL_CULL_FACE);
  glDisable(GL_DEPTH_TEST);
  glFrontFace(GL_CCW);
  gl::checkGl("ModelRenderer::draw");
}

void ModelRenderer::drawPrimitive(GpuModel& model, const ModelPose& pose, int node, int mesh,
                                  int index, const cv::Matx44f& model_to_camera,
                                  const cv::Matx44f& proj, const ModelLight& light) {
  const ModelAsset& a = model.asset();
  const ModelPrimitive& p = a.meshes[mesh].primitives[index];
  GpuModel::Primitive& g = model.impl_->meshes[mesh][index];
  applyMorph(p, g.vertices, g.applied_weights, pose.weights[node]);
  const ModelMaterial& m = materialOf(a, p);
  const ModelNode& n = a.nodes[node];
  const bool skinned = n.skin >= 0 && !p.joints.empty() && !p.weights.empty();
  const gl::Program& program = impl_->program(m, !p.normals.empty(), skinned);
  program.use();
  const cv::Matx44f model_view = model_to_camera * pose.world[node];
  const cv::Matx33f upper = model_view.get_minor<3, 3>(0, 0);
  setUniform(program, "u_model_to_camera", model_view);
  setUniform(program, "u_normal_matrix", cv::Matx33f(upper.inv().t()));
  setUniform(program, "u_projection", proj);
  if (skinned) {
    const std::vector<cv::Matx44f> joints = jointMatrices(a, pose, n.skin, node);
    if (joints.size() > static_cast<size_t>(kMaxJoints))
      throw Error(a.file.string() + ": /skins/" + std::to_string(n.skin) + ": " +
                  std::to_string(joints.size()) + " joints; lapar draws at most " +
                  std::to_string(kMaxJoints));
    glUniformMatrix4fv(program.uniform("u_joints"), static_cast<GLsizei>(joints.size()), GL_TRUE,
                       joints[0].val);
  }
  bindMaterial(program, model, m);
  setUniform(program, "u_light_dir", light.towards_light);
  setUniform(program, "u_light_color", light.color);
  setUniform(program, "u_sky", light.sky);
  setUniform(program, "u_ground", light.ground);
  setUniform(program, "u_opacity", light.opacity);
  // A mirroring transform turns the faces' winding round.
  glFrontFace(cv::determinant(upper) < 0 ? GL_CCW : GL_CW);
  if (m.double_sided) glDisable(GL_CULL_FACE);
  else glEnable(GL_CULL_FACE);
  glDepthMask(m.alpha_mode == AlphaMode::kBlend ? GL_FALSE : GL_TRUE);
  g.vao.bind();
  glDrawElements(g.mode, g.index_count, GL_UNSIGNED_INT, nullptr);
  glBindVertexArray(0);
}

void ModelRenderer::bindMaterial(const gl::Program& program, const GpuModel& model,
                                 const ModelMaterial& m) {
  const TextureSlot* slots[kSlots] = {&m.base_color_texture, &m.metallic_roughness_texture,
                                      &m.normal_texture, &m.occlusion_texture, &m.emissive_texture};
  const char* samplers[kSlots] = {"u_base_tex", "u_mr_tex", "u_normal_tex", "u_occlusion_tex",
                                  "u_emissive_tex"};
  std::array<cv::Matx33f, kSlots> transforms;
  for (int i = 0; i < kSlots; ++i) {
    const int t = slots[i]->texture;
    const gl::Texture& fallback = i == 2 ? impl_->flat_normal : impl_->white;
    (t >= 0 ? model.impl_->textures[t] : fallback).bind(i);
    setUniform(program, samplers[i], i);
    transforms[i] = slots[i]->uv_transform;
  }
  glUniformMatrix3fv(program.uniform("u_uv_transform"), kSlots, GL_TRUE, transforms[0].val);
  setUniform(program, "u_uv_set",
             cv::Vec4f(static_cast<float>(slots[0]->uv_set), static_cast<float>(slots[1]->uv_set),
                       static_cast<float>(slots[2]->uv_set), static_cast<float>(slots[3]->uv_set)));
  setUniform(program, "u_emissive_uv_set", static_cast<float>(slots[4]->uv_set));
  setUniform(program, "u_base_color", m.base_color);
  setUniform(program, "u_emissive", m.emissive);
  setUniform(program, "u_metal_rough_normal", cv::Vec3f(m.metallic, m.roughness, m.normal_texture.scale));
  setUniform(program, "u_occlusion_strength",
             m.occlusion_texture.texture >= 0 ? m.occlusion_texture.scale : 0.0f);
  setUniform(program, "u_alpha_cutoff", m.alpha_cutoff);
  setUniform(program, "u_double_sided", m.double_sided ? 1.0f : 0.0f);
}

}  // namespace lapar
