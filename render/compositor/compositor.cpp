#include "render/compositor/compositor.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>

#include <opencv2/core.hpp>

#include "media/error.h"
#include "media/geometry.h"
#include "render/compositor/color.h"
#include "render/compositor/dirty_region.h"
#include "render/compositor/polyline_mesh.h"
#include "render/compositor/texture_cache.h"
#include "render/gl/gl_check.h"
#include "render/gl/gl_uniforms.h"
#include "render/gl/shader_library.h"
#include "render/models/gltf_model.h"
#include "render/models/model_renderer.h"
#include "render/text/text_renderer.h"

namespace lapar {
namespace {

constexpr int kOverlayUnit = 3;
const char* const kBackgroundKey = "compositor/background";

cv::Vec4f premultiply(const Color& c) { return {c.r * c.a, c.g * c.a, c.b * c.a, c.a}; }

// GL window coordinates of the pixels x0..x1 (exclusive), as rect.vert.glsl wants them.
cv::Vec4f windowRect(const cv::Rect& r) {
  return {static_cast<float>(r.x), static_cast<float>(r.y), static_cast<float>(r.x + r.width),
          static_cast<float>(r.y + r.height)};
}

cv::Rect2f boundsOf(const std::array<cv::Point2f, 4>& p, float margin) {
  float x0 = p[0].x, x1 = p[0].x, y0 = p[0].y, y1 = p[0].y;
  for (const auto& q : p) {
    x0 = std::min(x0, q.x), x1 = std::max(x1, q.x);
    y0 = std::min(y0, q.y), y1 = std::max(y1, q.y);
  }
  return {x0 - margin, y0 - margin, x1 - x0 + 2 * margin, y1 - y0 + 2 * margin};
}

// A convex, non-degenerate quadrilateral (either winding): the image of a square under a
// homography that keeps it in front of the camera.
bool convexQuad(const std::array<cv::Point2f, 4>& p) {
  int sign = 0;
  for (int i = 0; i < 4; ++i) {
    const cv::Point2f a = p[(i + 1) % 4] - p[i], b = p[(i + 2) % 4] - p[(i + 1) % 4];
    const float cross = a.x * b.y - a.y * b.x;
    if (std::abs(cross) < 1e-4f) return false;
    const int s = cross > 0 ? 1 : -1;
    if (sign != 0 && s != sign) return false;
    sign = s;
  }
  return true;
}

gl::Texture makeTarget(GLenum format, int w, int h) {
  gl::Texture t = gl::Texture::create2D(format, w, h);
  t.setFilter(GL_LINEAR, GL_LINEAR);
  t.setWrap(GL_CLAMP_TO_EDGE, GL_CLAMP_TO_EDGE);
  return t;
}

}  // namespace

cv::Point2f FrameFit::toOutput(cv::Point2f p) const {
  return {static_cast<float>(scale * (p.x + 0.5) + offset.x - 0.5),
          static_cast<float>(scale * (p.y + 0.5) + offset.y - 0.5)};
}

cv::Rect2d FrameFit::outputRect() const {
  return {offset.x, offset.y, scale * frame.width, scale * frame.height};
}

FrameFit fitFrame(cv::Size frame, cv::Size output) {
  FrameFit fit;
  fit.frame = frame;
  if (frame.width <= 0 || frame.height <= 0) return fit;
  fit.scale = std::min(static_cast<double>(output.width) / frame.width,
                       static_cast<double>(output.height) / frame.height);
  fit.offset = {(output.width - fit.scale * frame.width) / 2,
                (output.height - fit.scale * frame.height) / 2};
  return fit;
}

struct Compositor::Impl {
  CompositorOptions options;
  cv::Size size;
  gl::VertexArray empty_vao;
  gl::VertexArray line_vao;
  gl::Buffer line_vbo;
  gl::Program polyline, rounded_rect, solid, present;
  // Compile-time variants of the quad, compose and overlay-to-YUV shaders, built on first use.
  std::map<std::string, gl::Program> variants;
  gl::Texture overlay;
  gl::Framebuffer overlay_fbo;
  gl::Texture rgba;
  gl::Framebuffer rgba_fbo;
  gl::Texture planes[3];
  gl::Framebuffer plane_fbos[3];
  TextureCache cache;
  std::unique_ptr<TextRenderer> text;
  Frame background;
  int64_t background_revision = 0;
  const gl::Texture* picture = nullptr;  // a GPU texture as the background
  bool fast_path = false;         // background planes go straight into the output planes
  bool planes_uploaded = false;   // this frame's background is in the output planes
  bool cpu_composite = false;     // this frame's composeI420 left the blend to the CPU
  FrameFit fit;
  DirtyRegion dirty;
  // glTF models (ModelItem): loaded on first use and kept by file; one depth buffer for all.
  std::map<std::string, std::unique_ptr<GpuModel>> models;
  std::unique_ptr<ModelRenderer> model_renderer;
  gl::Renderbuffer overlay_depth;
  std::vector<cv::Rect> depth_cleared;  // this frame: models' bounds, whose depth was cleared
  CompositorStats stats;
  cv::Matx44f rgb_to_yuv, yuv_to_rgb_out;

  explicit Impl(const CompositorOptions& o);
  const gl::Program& variant(const char* vertex, const char* fragment, const std::string& defines);
  const gl::Program& composeProgram(int mode, int background_kind, bool overlay);
  void startFrame(cv::Size frame_size);
  void drawRect(const cv::Rect& rect, cv::Size viewport);
  void drawQuad(const QuadItem& item);
  bool drawQuadIntoPlanes(const QuadItem& item, const GpuImage& image,
                          const cv::Matx33d& to_unit, const cv::Rect2f& bounds, bool mipmaps);
  void drawPolyline(const PolylineItem& item);
  // Text without a background box is batched: consecutive items become one draw call.
  void queueText(const TextItem& item);
  void flushText();
  std::vector<const TextItem*> text_batch;
  TextRenderer::Placed text_placed;
  uint64_t batch_generation = 0;
  void drawRoundedRect(const cv::Rect2f& box, float radius, const Color& fill);
  bool drawRoundedRectIntoPlanes(const cv::Rect2f& box, float radius, const cv::Vec4f& color);
  void fillRoundedBox(const cv::Rect2f& box, float radius, const cv::Vec4f& color,
                      cv::Size target_size);
  void drawRectItem(const RectItem& item);
  void drawModel(const ModelItem& item);
  GpuModel& model(const std::string& file);
  void prepareDepth(const cv::Rect2f& bounds);
  // Items may be drawn straight into the GPU output planes, skipping the overlay: export only
  // (no RGBA composite wanted), on the fast path, with the blend on the GPU.
  bool intoPlanesOnGpu() const { return !options.rgba_output && !options.blend_on_cpu && fast_path; }
  // Uploads (if needed) and binds the background's textures to units 0-2; returns its kind
  // for the compose variant (0 none, 1 I420, 2 RGB).
  int bindBackgroundTextures(const gl::Texture* replacement, cv::Matx44f* yuv_to_rgb);
  // Binds the compose variant for `mode` with every uniform set.
  const gl::Program& useCompose(int mode, const gl::Texture* replacement);
  void uploadPlanes();
  void blendOverlayIntoPlanes();
  void composePlanes(const gl::Texture* replacement);
};

Compositor::Impl::Impl(const CompositorOptions& o) : options(o), size(o.width, o.height) {
  if (size.width <= 0 || size.height <= 0 || size.width % 2 || size.height % 2)
    throw UsageError("output size must be even and positive, got " + std::to_string(size.width) +
                     "x" + std::to_string(size.height));
  empty_vao = gl::VertexArray::create();
  line_vao = gl::VertexArray::create();
  line_vbo = gl::Buffer::create();
  line_vao.bind();
  line_vbo.bind(GL_ARRAY_BUFFER);
  const GLsizei stride = sizeof(PolylineVertex);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, stride, nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(offsetof(PolylineVertex, across)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(offsetof(PolylineVertex, along)));
  glBindVertexArray(0);

  polyline = buildProgram("polyline.vert.glsl", "polyline.frag.glsl");
  rounded_rect = buildProgram("rect.vert.glsl", "rounded_rect.frag.glsl");
  solid = buildProgram("rect.vert.glsl", "solid.frag.glsl");
  present = buildProgram("rect.vert.glsl", "present.frag.glsl");

  overlay = makeTarget(GL_RGBA8, size.width, size.height);
  overlay_fbo = gl::Framebuffer::createWithColor(overlay);
  glClearColor(0, 0, 0, 0);
  glClear(GL_COLOR_BUFFER_BIT);
  for (int i = 0; i < 3; ++i) {
    const int div = i == 0 ? 1 : 2;
    planes[i] = makeTarget(GL_R8, size.width / div, size.height / div);
    plane_fbos[i] = gl::Framebuffer::createWithColor(planes[i]);
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  rgb_to_yuv = rgbToYuvMatrix(o.output_matrix, o.output_range);
  text = std::make_unique<TextRenderer>(o.font);
  dirty.reset(size);
  gl::checkGl("Compositor setup");
}

const gl::Program& Compositor::Impl::variant(const char* vertex, const char* fragment,
                                             const std::string& defines) {
  const std::string key = std::string(fragment) + "\n" + defines;
  auto it = variants.find(key);
  if (it == variants.end())
    it = variants.emplace(key, buildProgram(vertex, fragment, defines)).first;
  return it->second;
}

const gl::Program& Compositor::Impl::composeProgram(int mode, int background_kind, bool over) {
  return variant("rect.vert.glsl", "compose.frag.glsl",
                 "#define MODE " + std::to_string(mode) + "\n#define BACKGROUND " +
                     std::to_string(background_kind) + "\n#define OVERLAY " +
                     (over ? "1" : "0") + "\n");
}

void Compositor::Impl::startFrame(cv::Size frame_size) {
  // The overlay is transparent outside last frame's dirty rectangles: clear only those.
  overlay_fbo.bind();
  glEnable(GL_SCISSOR_TEST);
  glClearColor(0, 0, 0, 0);
  for (const cv::Rect& r : dirty.rects()) {
    glScissor(r.x, r.y, r.width, r.height);
    glClear(GL_COLOR_BUFFER_BIT);
  }
  glDisable(GL_SCISSOR_TEST);
  dirty.clear();
  depth_cleared.clear();
  cpu_composite = false;
  fit = fitFrame(frame_size, size);
  cache.endFrame();
  ++stats.frames;
}

void Compositor::Impl::drawRect(const cv::Rect& rect, cv::Size viewport) {
  GLint program = 0;
  glGetIntegerv(GL_CURRENT_PROGRAM, &program);
  glUniform4fv(glGetUniformLocation(program, "u_rect"), 1, windowRect(rect).val);
  glUniform2f(glGetUniformLocation(program, "u_viewport"), static_cast<float>(viewport.width),
              static_cast<float>(viewport.height));
  empty_vao.bind();
  glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
}

void Compositor::Impl::drawQuad(const QuadItem& item) {
  std::array<cv::Point2f, 4> corners;
  for (int i = 0; i < 4; ++i) corners[i] = fit.toOutput(item.corners[i]);
  if (!convexQuad(corners) || item.opacity <= 0.0f) {
    stats.skipped_items += item.opacity > 0.0f;
    return;
  }
  const cv::Rect2f bounds = boundsOf(corners, 1.5f) & cv::Rect2f(-0.5f, -0.5f, size.width, size.height);
  if (bounds.area() <= 0) return;
  // Minified pictures need a mip chain to avoid shimmering.
  const double shown_px = cv::norm(corners[1] - corners[0]) + cv::norm(corners[2] - corners[3]);
  const double source_px = item.image.width() * item.source_uv.width * 2.0;
  const bool minified = source_px > 1.5 * shown_px;
  const GpuImage& image = cache.get(item.image, minified);

  const std::array<cv::Point2d, 4> unit = {cv::Point2d(0, 0), cv::Point2d(1, 0), cv::Point2d(1, 1),
                                           cv::Point2d(0, 1)};
  std::array<cv::Point2d, 4> dst;
  for (int i = 0; i < 4; ++i) dst[i] = corners[i];
  cv::Matx33d to_unit = homographyFromQuads(unit, dst).inv();
  const cv::Point2d centre = 0.25 * (dst[0] + dst[1] + dst[2] + dst[3]);
  if ((to_unit * cv::Vec3d(centre.x, centre.y, 1))[2] < 0) to_unit = -to_unit;

  if (drawQuadIntoPlanes(item, image, to_unit, bounds, image.mipmapped)) return;
  const int kind = image.kind == GpuImage::Kind::kI420 ? 1 : image.kind == GpuImage::Kind::kRgb ? 2 : 0;
  const gl::Program& quad =
      variant("rect.vert.glsl", "quad.frag.glsl",
              "#define KIND " + std::to_string(kind) + "\n#define ANTIALIAS " +
                  (item.antialias ? "1" : "0") + "\n");
  quad.use();
  setUniform(quad, "u_viewport", cv::Vec2f(size.width, size.height));
  setUniform(quad, "u_pixel_to_unit", cv::Matx33f(to_unit));
  setUniform(quad, "u_source_uv", cv::Vec4f(item.source_uv.x, item.source_uv.y,
                                            item.source_uv.width, item.source_uv.height));
  setUniform(quad, "u_yuv_to_rgb", yuvToRgbMatrix(image.matrix, image.range));
  setUniform(quad, "u_opacity", std::clamp(item.opacity, 0.0f, 1.0f));
  const char* samplers[3] = {"u_tex0", "u_tex1", "u_tex2"};
  for (int i = 0; i < 3; ++i) {
    setUniform(quad, samplers[i], i);
    if (image.planes[i]) image.planes[i].bind(i);
  }
  const cv::Rect pixels(cv::Point(static_cast<int>(std::floor(bounds.x + 0.5f)),
                                  static_cast<int>(std::floor(bounds.y + 0.5f))),
                        cv::Point(static_cast<int>(std::ceil(bounds.br().x + 0.5f)),
                                  static_cast<int>(std::ceil(bounds.br().y + 0.5f))));
  drawRect(pixels & cv::Rect(0, 0, size.width, size.height), size);
  dirty.add(bounds);
}

bool Compositor::Impl::drawQuadIntoPlanes(const QuadItem& item, const GpuImage& image,
                                           const cv::Matx33d& to_unit, const cv::Rect2f& bounds,
                                           bool mipmaps) {
  // Only when it is exactly equivalent: an opaque video picture over nothing drawn before it,
  // on the fast path, with no RGBA composite wanted.
  if (!intoPlanesOnGpu() || image.kind != GpuImage::Kind::kI420 || item.opacity < 1.0f ||
      !item.antialias || dirty.intersects(bounds))
    return false;
  if (!planes_uploaded) uploadPlanes();
  const bool convert = image.matrix != options.output_matrix || image.range != options.output_range;
  const cv::Matx44f to_output = rgb_to_yuv * yuvToRgbMatrix(image.matrix, image.range);
  const cv::Rect pixels(cv::Point(static_cast<int>(std::floor(bounds.x + 0.5f)) & ~1,
                                  static_cast<int>(std::floor(bounds.y + 0.5f)) & ~1),
                        cv::Point((static_cast<int>(std::ceil(bounds.br().x + 0.5f)) + 1) & ~1,
                                  (static_cast<int>(std::ceil(bounds.br().y + 0.5f)) + 1) & ~1));
  const cv::Rect clipped = pixels & cv::Rect(0, 0, size.width, size.height);
  glEnable(GL_BLEND);
  glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  for (int i = 0; i < 3; ++i) {
    const gl::Program& program =
        variant("rect.vert.glsl", "quad_plane.frag.glsl",
                "#define PLANE " + std::to_string(i) + "\n#define CONVERT " +
                    (convert ? "1" : "0") + "\n#define MIPMAPS " + (mipmaps ? "1" : "0") + "\n");
    program.use();
    setUniform(program, "u_pixel_to_unit", cv::Matx33f(to_unit));
    setUniform(program, "u_source_uv", cv::Vec4f(item.source_uv.x, item.source_uv.y,
                                                 item.source_uv.width, item.source_uv.height));
    setUniform(program, "u_convert", to_output);
    const char* samplers[3] = {"u_tex0", "u_tex1", "u_tex2"};
    for (int k = 0; k < 3; ++k) {
      setUniform(program, samplers[k], k);
      image.planes[k].bind(k);
    }
    plane_fbos[i].bind();
    const cv::Size plane_size(planes[i].width(), planes[i].height());
    glViewport(0, 0, plane_size.width, plane_size.height);
    const cv::Rect r = i == 0 ? clipped
                              : cv::Rect(clipped.x / 2, clipped.y / 2, clipped.width / 2,
                                         clipped.height / 2);
    drawRect(r, plane_size);
  }
  // Back to the overlay layer for the items after this one.
  overlay_fbo.bind();
  glViewport(0, 0, size.width, size.height);
  ++stats.direct_quads;
  return true;
}

void Compositor::Impl::drawPolyline(const PolylineItem& item) {
  if (item.color.a <= 0.0f) return;
  std::vector<cv::Point2f> points;
  points.reserve(item.points.size());
  for (const auto& p : item.points) points.push_back(fit.toOutput(p));
  const float scale = static_cast<float>(fit.scale);
  const PolylineMesh mesh = tessellatePolyline(points, item.closed, item.width_px * scale);
  if (mesh.strip.empty()) return;
  line_vbo.setData(GL_ARRAY_BUFFER, mesh.strip.size() * sizeof(PolylineVertex), mesh.strip.data(),
                   GL_STREAM_DRAW);
  polyline.use();
  setUniform(polyline, "u_viewport", cv::Vec2f(size.width, size.height));
  cv::Vec4f color = premultiply(item.color) * mesh.alpha_scale;
  setUniform(polyline, "u_color", color);
  setUniform(polyline, "u_half_width", mesh.half_width);
  setUniform(polyline, "u_length", mesh.closed ? -1.0f : mesh.length);
  const bool dashed = item.dash_px > 0 && item.gap_px > 0;
  setUniform(polyline, "u_dash", cv::Vec3f(dashed ? item.dash_px * scale : 0.0f,
                                           item.gap_px * scale, item.dash_offset_px * scale));
  line_vao.bind();
  glDrawArrays(GL_TRIANGLE_STRIP, 0, static_cast<GLsizei>(mesh.strip.size()));
  // One dirty rectangle per strip segment, so an outline does not mark its whole interior.
  for (size_t k = 0; k + 3 < mesh.strip.size(); k += 2) {
    float x0 = mesh.strip[k].x, x1 = x0, y0 = mesh.strip[k].y, y1 = y0;
    for (size_t j = k + 1; j < k + 4; ++j) {
      x0 = std::min(x0, mesh.strip[j].x), x1 = std::max(x1, mesh.strip[j].x);
      y0 = std::min(y0, mesh.strip[j].y), y1 = std::max(y1, mesh.strip[j].y);
    }
    dirty.add(cv::Rect2f(x0 - 1, y0 - 1, x1 - x0 + 2, y1 - y0 + 2));
  }
}

void Compositor::Impl::queueText(const TextItem& item) {
  if (item.utf8.empty()) return;
  const float scale = static_cast<float>(fit.scale);
  if (item.background.a > 0.0f) {
    // Its box must cover what was drawn before it: no batching across it.
    flushText();
    TextRenderer::Placed placed;
    text->layout(item, fit.toOutput(item.position), scale, placed);
    if (placed.box.area() <= 0) return;
    drawRoundedRect(placed.box, item.size_px * scale * 0.25f, item.background);
    text->draw(placed, size);
    dirty.add(placed.box);
    return;
  }
  text_batch.push_back(&item);
  const size_t before = text_placed.vertices.size();
  text->layout(item, fit.toOutput(item.position), scale, text_placed);
  if (text_placed.atlas_generation != text->atlasGeneration() ||
      (before > 0 && text_placed.atlas_generation != batch_generation)) {
    // The atlas started afresh while laying out: earlier glyphs' uvs are stale, redo them all.
    text_placed = {};
    for (const TextItem* t : text_batch)
      text->layout(*t, fit.toOutput(t->position), scale, text_placed);
  }
  batch_generation = text_placed.atlas_generation;
  dirty.add(text_placed.box);
}

void Compositor::Impl::flushText() {
  if (!text_placed.vertices.empty()) text->draw(text_placed, size);
  text_batch.clear();
  text_placed = {};
}

// `box` in output pixels, its edges (OpenCV convention: pixel i spans i - 0.5 .. i + 0.5).
void Compositor::Impl::drawRoundedRect(const cv::Rect2f& box, float radius, const Color& fill) {
  if (fill.a <= 0.0f || box.width <= 0 || box.height <= 0) return;
  radius = std::clamp(radius, 0.0f, std::min(box.width, box.height) / 2);
  const cv::Vec4f color = premultiply(fill);
  if (drawRoundedRectIntoPlanes(box, radius, color)) return;
  // Over nothing drawn yet this frame, blending with the transparent layer is a plain write.
  const bool over_nothing = !dirty.intersects(box);
  if (over_nothing) glDisable(GL_BLEND);
  fillRoundedBox(box, radius, color, size);
  if (over_nothing) glEnable(GL_BLEND);
  dirty.add(box);
}

// On the export fast path a panel over nothing drawn before it blends straight into the output
// planes (its colour converted once), skipping the overlay layer's write, clear and conversion:
// HUD panels are the largest things the HUD draws. Blending is linear, so this equals blending
// in RGB and converting; chroma samples use the box at half resolution (their coverage is the
// 2x2 block's area).
bool Compositor::Impl::drawRoundedRectIntoPlanes(const cv::Rect2f& box, float radius,
                                                 const cv::Vec4f& color) {
  if (!intoPlanesOnGpu() || dirty.intersects(box)) return false;
  if (!planes_uploaded) uploadPlanes();
  const cv::Vec4f yuv = rgb_to_yuv * color;
  glEnable(GL_BLEND);
  glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  for (int i = 0; i < 3; ++i) {
    plane_fbos[i].bind();
    const cv::Size plane_size(planes[i].width(), planes[i].height());
    glViewport(0, 0, plane_size.width, plane_size.height);
    const cv::Rect2f plane_box =
        i == 0 ? box
               : cv::Rect2f((box.x + 0.5f) / 2 - 0.5f, (box.y + 0.5f) / 2 - 0.5f, box.width / 2,
                            box.height / 2);
    fillRoundedBox(plane_box, i == 0 ? radius : radius / 2, cv::Vec4f(yuv[i], 0, 0, color[3]),
                   plane_size);
  }
  overlay_fbo.bind();
  glViewport(0, 0, size.width, size.height);
  ++stats.direct_rects;
  return true;
}

// The fully covered inside is filled with a constant colour and only the rim (soft edges and
// rounded corners) runs the distance-field shader: on llvmpipe that is several times cheaper.
void Compositor::Impl::fillRoundedBox(const cv::Rect2f& box, float radius,
                                      const cv::Vec4f& color, cv::Size target_size) {
  const cv::Rect target(0, 0, target_size.width, target_size.height);
  // GL window coordinates of the box's edges are OpenCV edges + 0.5.
  const float x0 = box.x + 0.5f, y0 = box.y + 0.5f;
  const float x1 = box.br().x + 0.5f, y1 = box.br().y + 0.5f;
  const cv::Rect outer(cv::Point(static_cast<int>(std::floor(x0)), static_cast<int>(std::floor(y0))),
                       cv::Point(static_cast<int>(std::ceil(x1)), static_cast<int>(std::ceil(y1))));
  const float rim = std::max(radius, 1.0f);
  cv::Rect inner(cv::Point(static_cast<int>(std::ceil(x0 + rim)), static_cast<int>(std::ceil(y0 + rim))),
                 cv::Point(static_cast<int>(std::floor(x1 - rim)),
                           static_cast<int>(std::floor(y1 - rim))));
  if (inner.width <= 0 || inner.height <= 0) inner = cv::Rect(outer.x, outer.y, 0, 0);
  if (inner.area() > 0) {
    solid.use();
    setUniform(solid, "u_color", color);
    drawRect(inner & target, target_size);
  }
  rounded_rect.use();
  setUniform(rounded_rect, "u_box", cv::Vec4f(box.x, box.y, box.br().x, box.br().y));
  setUniform(rounded_rect, "u_radius", radius);
  setUniform(rounded_rect, "u_color", color);
  const cv::Rect strips[4] = {
      cv::Rect(cv::Point(outer.x, outer.y), cv::Point(outer.br().x, inner.y)),
      cv::Rect(cv::Point(outer.x, inner.br().y), outer.br()),
      cv::Rect(cv::Point(outer.x, inner.y), cv::Point(inner.x, inner.br().y)),
      cv::Rect(cv::Point(inner.br().x, inner.y), cv::Point(outer.br().x, inner.br().y))};
  for (const cv::Rect& strip : strips) {
    const cv::Rect clipped = strip & target;
    if (clipped.area() > 0) drawRect(clipped, target_size);
  }
}

void Compositor::Impl::drawRectItem(const RectItem& item) {
  const cv::Point2f a = fit.toOutput(item.rect.tl()), b = fit.toOutput(item.rect.br());
  // toOutput maps pixel centres; the rectangle's edges scale about the same fit.
  const float scale = static_cast<float>(fit.scale);
  drawRoundedRect(cv::Rect2f(a, b), item.corner_radius_px * scale, item.fill);
}

GpuModel& Compositor::Impl::model(const std::string& file) {
  auto it = models.find(file);
  if (it == models.end()) {
    auto asset = std::make_shared<const ModelAsset>(loadModel(file));
    it = models.emplace(file, std::make_unique<GpuModel>(std::move(asset))).first;
  }
  return *it->second;
}

// The overlay layer gets a depth buffer with the first model; each frame it is cleared where
// models will draw (where no model this frame has drawn yet, so they depth-test each other).
void Compositor::Impl::prepareDepth(const cv::Rect2f& bounds) {
  if (!overlay_depth) {
    overlay_depth = gl::Renderbuffer::create(GL_DEPTH24_STENCIL8, size.width, size.height);
    overlay_fbo.attachDepth(overlay_depth);
    overlay_fbo.checkComplete("Compositor model depth");
    model_renderer = std::make_unique<ModelRenderer>();
  }
  const cv::Rect target(0, 0, size.width, size.height);
  const cv::Rect pixels = cv::Rect(cv::Point(static_cast<int>(std::floor(bounds.x + 0.5f)),
                                             static_cast<int>(std::floor(bounds.y + 0.5f))),
                                   cv::Point(static_cast<int>(std::ceil(bounds.br().x + 0.5f)),
                                             static_cast<int>(std::ceil(bounds.br().y + 0.5f)))) &
                          target;
  glEnable(GL_SCISSOR_TEST);
  glClearDepth(1.0);
  for (const cv::Rect& r : rectMinus(pixels, depth_cleared)) {
    glScissor(r.x, r.y, r.width, r.height);
    glClear(GL_DEPTH_BUFFER_BIT);
    depth_cleared.push_back(r);
  }
  glDisable(GL_SCISSOR_TEST);
}

namespace {

// Grows [x0, x1] x [y0, y1] by a camera-frame point's projection.
void growByProjection(const cv::Vec3f& q, const cv::Matx33d& k, cv::Vec4f& box) {
  const float u = static_cast<float>(k(0, 0) * q[0] / q[2] + k(0, 2));
  const float v = static_cast<float>(k(1, 1) * q[1] / q[2] + k(1, 2));
  box = {std::min(box[0], u), std::min(box[1], v), std::max(box[2], u), std::max(box[3], v)};
}

// Grows the box by the part of a camera-frame box (8 corners) in front of the near plane: its
// corners there and where its 12 edges cross the plane (GL clips the rest away, so a shaft
// reaching past the lens does not mark the whole frame).
void growByClippedBox(const std::array<cv::Vec3f, 8>& c, float near_z, const cv::Matx33d& k,
                      cv::Vec4f& box) {
  for (const cv::Vec3f& q : c)
    if (q[2] >= near_z) growByProjection(q, k, box);
  for (int a = 0; a < 8; ++a)
    for (int bit = 1; bit < 8; bit <<= 1) {
      if (a & bit) continue;
      const cv::Vec3f &p = c[a], &q = c[a | bit];
      if ((p[2] < near_z) == (q[2] < near_z)) continue;
      const float t = (near_z - p[2]) / (q[2] - p[2]);
      cv::Vec3f on_plane = p + t * (q - p);
      on_plane[2] = near_z;
      growByProjection(on_plane, k, box);
    }
}

// Where a posed model can land in output pixels: its primitives' boxes, clipped at the near
// plane, projected.
cv::Rect2f modelBounds(const ModelAsset& a, const ModelPose& pose, const cv::Matx44f& to_camera,
                       const cv::Matx33d& k, float near_z, cv::Size size) {
  cv::Vec4f box(1e30f, 1e30f, -1e30f, -1e30f);
  for (size_t n = 0; n < a.nodes.size(); ++n) {
    if (a.nodes[n].mesh < 0) continue;
    // Skinned vertices go where their joints take them, not where the node's box says.
    if (a.nodes[n].skin >= 0) return cv::Rect2f(-1, -1, size.width + 2, size.height + 2);
    const cv::Matx44f to_frame = to_camera * pose.world[n];
    for (const ModelPrimitive& p : a.meshes[a.nodes[n].mesh].primitives) {
      std::array<cv::Vec3f, 8> corners;
      for (int c = 0; c < 8; ++c) {
        const cv::Vec4f q = to_frame * cv::Vec4f((c & 1 ? p.max : p.min)[0],
                                                 (c & 2 ? p.max : p.min)[1],
                                                 (c & 4 ? p.max : p.min)[2], 1);
        corners[c] = {q[0], q[1], q[2]};
      }
      growByClippedBox(corners, near_z, k, box);
    }
  }
  if (box[2] < box[0]) return {};
  return cv::Rect2f(box[0] - 2, box[1] - 2, box[2] - box[0] + 4, box[3] - box[1] + 4);
}

}  // namespace

void Compositor::Impl::drawModel(const ModelItem& item) {
  if (item.opacity <= 0.0f || item.file.empty()) return;
  GpuModel& m = model(item.file);
  // The frame's intrinsics in output pixels: toOutput is u -> s (u + 0.5) + offset - 0.5.
  const double s = fit.scale;
  const cv::Matx33d to_output(s, 0, 0.5 * s + fit.offset.x - 0.5, 0, s, 0.5 * s + fit.offset.y - 0.5,
                              0, 0, 1);
  ModelCamera camera;
  camera.camera_matrix = to_output * item.camera_matrix;
  camera.image_size = size;
  const ModelPose pose = poseModel(m.asset(), item.animation, item.time_s);
  ModelLight light;
  light.opacity = std::clamp(item.opacity, 0.0f, 1.0f);
  const cv::Rect2f bounds = modelBounds(m.asset(), pose, item.model_to_camera,
                                        camera.camera_matrix, static_cast<float>(camera.near_z),
                                        size);
  prepareDepth(bounds);
  model_renderer->draw(m, pose, item.model_to_camera, camera, light);
  dirty.add(bounds);
  glEnable(GL_BLEND);
  glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
}

int Compositor::Impl::bindBackgroundTextures(const gl::Texture* replacement,
                                             cv::Matx44f* yuv_to_rgb) {
  const gl::Texture* shown = replacement ? replacement : picture;
  if (shown) {
    shown->bind(0);
    return 2;
  }
  if (background.empty()) return 0;
  ImageSource source;
  source.key = kBackgroundKey;
  source.revision = background_revision;
  source.frame = background;
  const GpuImage& image = cache.get(source, false);
  for (int i = 0; i < 3; ++i)
    if (image.planes[i]) image.planes[i].bind(i);
  *yuv_to_rgb = yuvToRgbMatrix(image.matrix, image.range);
  return image.kind == GpuImage::Kind::kI420 ? 1 : 2;
}

const gl::Program& Compositor::Impl::useCompose(int mode, const gl::Texture* replacement) {
  cv::Matx44f yuv_to_rgb = cv::Matx44f::eye();
  const int kind = bindBackgroundTextures(replacement, &yuv_to_rgb);
  const gl::Program& program = composeProgram(mode, kind, replacement == nullptr);
  program.use();
  setUniform(program, "u_yuv_to_rgb", yuv_to_rgb);
  setUniform(program, "u_bg0", 0);
  setUniform(program, "u_bg1", 1);
  setUniform(program, "u_bg2", 2);
  overlay.bind(kOverlayUnit);
  setUniform(program, "u_overlay", kOverlayUnit);
  setUniform(program, "u_target_size", cv::Vec2f(size.width, size.height));
  const bool full = replacement || picture;
  const cv::Rect2d r = full ? cv::Rect2d(0, 0, size.width, size.height) : fit.outputRect();
  setUniform(program, "u_fit", cv::Vec4f(r.x, r.y, r.x + r.width, r.y + r.height));
  const Color& l = options.letterbox;
  setUniform(program, "u_letterbox", cv::Vec4f(l.r, l.g, l.b, 1.0f));
  setUniform(program, "u_rgb_to_yuv", rgb_to_yuv);
  return program;
}

void Compositor::Impl::uploadPlanes() {
  const YuvPlanes& yuv = background.yuv;
  const cv::Mat* sources[3] = {&yuv.y, &yuv.u, &yuv.v};
  for (int i = 0; i < 3; ++i) {
    planes[i].bind(0);
    planes[i].upload(GL_RED, GL_UNSIGNED_BYTE, sources[i]->data, sources[i]->step[0]);
  }
  planes_uploaded = true;
}

void Compositor::Impl::blendOverlayIntoPlanes() {
  if (!planes_uploaded) uploadPlanes();
  if (dirty.empty()) return;
  stats.blended_px += dirty.area();
  overlay.bind(kOverlayUnit);
  glEnable(GL_BLEND);
  glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  for (int i = 0; i < 3; ++i) {
    const gl::Program& program = variant("rect.vert.glsl", "overlay_to_yuv.frag.glsl",
                                         "#define PLANE " + std::to_string(i) + "\n");
    program.use();
    setUniform(program, "u_overlay", kOverlayUnit);
    setUniform(program, "u_target_size", cv::Vec2f(size.width, size.height));
    setUniform(program, "u_rgb_to_yuv", rgb_to_yuv);
    plane_fbos[i].bind();
    const cv::Size plane_size(planes[i].width(), planes[i].height());
    glViewport(0, 0, plane_size.width, plane_size.height);
    for (const cv::Rect& r : dirty.rects()) {
      const cv::Rect pr = i == 0 ? r : cv::Rect(r.x / 2, r.y / 2, r.width / 2, r.height / 2);
      drawRect(pr, plane_size);
    }
  }
  glDisable(GL_BLEND);
}

void Compositor::Impl::composePlanes(const gl::Texture* replacement) {
  for (int i = 0; i < 3; ++i) {
    useCompose(i + 1, replacement);
    plane_fbos[i].bind();
    const cv::Size plane_size(planes[i].width(), planes[i].height());
    glViewport(0, 0, plane_size.width, plane_size.height);
    drawRect(cv::Rect(0, 0, plane_size.width, plane_size.height), plane_size);
  }
}

Compositor::Compositor(const CompositorOptions& options)
    : impl_(std::make_unique<Impl>(options)) {}

Compositor::~Compositor() = default;

void Compositor::beginFrame(const Frame& background) {
  if (background.empty()) throw Error("Compositor::beginFrame: the background frame is empty");
  Impl& d = *impl_;
  d.background = background;
  d.picture = nullptr;
  ++d.background_revision;
  const YuvPlanes& yuv = background.yuv;
  d.fast_path = !yuv.empty() && yuv.y.size() == d.size && yuv.matrix == d.options.output_matrix &&
                yuv.range == d.options.output_range;
  d.planes_uploaded = false;
  d.startFrame({background.width(), background.height()});
}

void Compositor::beginFrame(cv::Size frame_size) {
  impl_->background = Frame{};
  impl_->picture = nullptr;
  impl_->fast_path = false;
  impl_->planes_uploaded = false;
  impl_->startFrame(frame_size);
}

void Compositor::beginFrame(const gl::Texture& picture) {
  if (picture.width() != impl_->size.width || picture.height() != impl_->size.height)
    throw Error("Compositor::beginFrame: the background texture is not output-sized");
  impl_->background = Frame{};
  impl_->picture = &picture;
  impl_->fast_path = false;
  impl_->planes_uploaded = false;
  impl_->startFrame(impl_->size);
}

void Compositor::uploadBackground() {
  Impl& d = *impl_;
  if (d.fast_path) {
    if (!d.planes_uploaded && !d.options.blend_on_cpu) d.uploadPlanes();
  } else if (!d.background.empty()) {
    ImageSource source;
    source.key = kBackgroundKey;
    source.revision = d.background_revision;
    source.frame = d.background;
    d.cache.get(source, false);
  }
}

void Compositor::draw(const DrawList& list) {
  Impl& d = *impl_;
  d.overlay_fbo.bind();
  glViewport(0, 0, d.size.width, d.size.height);
  glEnable(GL_BLEND);
  glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  for (const DrawItem& item : list.items) {
    if (const auto* t = std::get_if<TextItem>(&item)) {
      d.queueText(*t);
      continue;
    }
    d.flushText();
    if (const auto* q = std::get_if<QuadItem>(&item)) d.drawQuad(*q);
    else if (const auto* l = std::get_if<PolylineItem>(&item)) d.drawPolyline(*l);
    else if (const auto* r = std::get_if<RectItem>(&item)) d.drawRectItem(*r);
    else if (const auto* m = std::get_if<ModelItem>(&item)) d.drawModel(*m);
  }
  d.flushText();
  glDisable(GL_BLEND);
}

const gl::Texture& Compositor::composeRgba() {
  Impl& d = *impl_;
  if (!d.rgba) {  // made on first use: export-only pipelines never need it
    d.rgba = makeTarget(GL_RGBA8, d.size.width, d.size.height);
    d.rgba_fbo = gl::Framebuffer::createWithColor(d.rgba);
  }
  d.useCompose(0, nullptr);
  d.rgba_fbo.bind();
  glViewport(0, 0, d.size.width, d.size.height);
  d.drawRect(cv::Rect(0, 0, d.size.width, d.size.height), d.size);
  return d.rgba;
}

void Compositor::composeI420() {
  Impl& d = *impl_;
  if (d.fast_path && d.options.blend_on_cpu) {
    d.cpu_composite = true;
    d.stats.blended_px += d.dirty.area();
    ++d.stats.fast_path_frames;
  } else if (d.fast_path) {
    d.blendOverlayIntoPlanes();
    ++d.stats.fast_path_frames;
  } else {
    d.composePlanes(nullptr);
  }
}

void Compositor::composeI420(const gl::Texture& picture) {
  if (picture.width() != impl_->size.width || picture.height() != impl_->size.height)
    throw Error("Compositor::composeI420: the picture is not output-sized");
  impl_->cpu_composite = false;
  impl_->composePlanes(&picture);
}

std::optional<CpuComposite> Compositor::cpuComposite() const {
  const Impl& d = *impl_;
  if (!d.cpu_composite) return std::nullopt;
  return CpuComposite{d.background.yuv, d.dirty.rects(), d.rgb_to_yuv};
}

const gl::Framebuffer& Compositor::overlayFramebuffer() const { return impl_->overlay_fbo; }

const gl::Texture& Compositor::plane(int index) const { return impl_->planes[index]; }
const gl::Texture& Compositor::overlay() const { return impl_->overlay; }
const gl::Framebuffer& Compositor::planeFramebuffer(int index) const {
  return impl_->plane_fbos[index];
}

cv::Mat Compositor::readRgba() {
  Impl& d = *impl_;
  if (!d.rgba) throw Error("Compositor::readRgba: call composeRgba first");
  cv::Mat out(d.size, CV_8UC4);
  d.rgba_fbo.bind(GL_READ_FRAMEBUFFER);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, d.size.width, d.size.height, GL_RGBA, GL_UNSIGNED_BYTE, out.data);
  gl::checkGl("Compositor::readRgba");
  return out;
}

void Compositor::present(int window_width, int window_height) {
  Impl& d = *impl_;
  if (!d.rgba) throw Error("Compositor::present: call composeRgba first");
  const cv::Size window(window_width, window_height);
  const FrameFit fit = fitFrame(d.size, window);
  const cv::Rect2d r = fit.outputRect();
  glViewport(0, 0, window_width, window_height);
  d.present.use();
  d.rgba.bind(0);
  setUniform(d.present, "u_frame", 0);
  setUniform(d.present, "u_fit", cv::Vec4f(r.x, r.y, r.x + r.width, r.y + r.height));
  setUniform(d.present, "u_window", cv::Vec2f(window_width, window_height));
  const Color& l = d.options.letterbox;
  setUniform(d.present, "u_letterbox", cv::Vec4f(l.r, l.g, l.b, 1.0f));
  d.drawRect(cv::Rect(0, 0, window_width, window_height), window);
}

const FrameFit& Compositor::fit() const { return impl_->fit; }
cv::Size Compositor::outputSize() const { return impl_->size; }
const CompositorStats& Compositor::stats() const { return impl_->stats; }

}  // namespace lapar
