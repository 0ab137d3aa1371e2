#include "render/text/text_renderer.h"

#include <cmath>

#include "render/gl/gl_check.h"
#include "render/gl/shader_library.h"
#include "render/text/font.h"

namespace lapar {

TextRenderer::TextRenderer(const std::string& font_family_or_path)
    : font_(Font::open(font_family_or_path, FontOptions{2048, 1})) {
  program_ = buildProgram("text.vert.glsl", "text.frag.glsl");
  vao_ = gl::VertexArray::create();
  vbo_ = gl::Buffer::create();
  vao_.bind();
  vbo_.bind(GL_ARRAY_BUFFER);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(GlyphVertex), nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, sizeof(GlyphVertex),
                        reinterpret_cast<void*>(offsetof(GlyphVertex, u)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, sizeof(GlyphVertex),
                        reinterpret_cast<void*>(offsetof(GlyphVertex, r)));
  glBindVertexArray(0);
}

TextRenderer::~TextRenderer() = default;

void TextRenderer::layout(const TextItem& item, cv::Point2f position, float scale,
                          Placed& placed) {
  const cv::Vec4f c(item.color.r * item.color.a, item.color.g * item.color.a,
                    item.color.b * item.color.a, item.color.a);
  const TextLayout text = font_->layout(item.utf8, item.size_px * scale, item.align);
  const float pad = item.padding_px * scale;
  cv::Point2f origin = position + cv::Point2f(0, pad);
  if (item.align == TextAlign::kLeft) origin.x += pad;
  if (item.align == TextAlign::kRight) origin.x -= pad;
  // Glyphs are rasterised at whole-pixel sizes: put the origin on a pixel edge to keep them crisp
  // (an edge is at k - 0.5 in OpenCV pixel coordinates).
  origin = {std::round(origin.x + 0.5f) - 0.5f, std::round(origin.y + 0.5f) - 0.5f};
  const cv::Rect2f& b = text.bounds;
  placed.box = cv::Rect2f(origin.x + b.x - pad, origin.y + b.y - pad, b.width + 2 * pad,
                          b.height + 2 * pad);
  for (const GlyphQuad& g : text.glyphs) {
    const float x0 = origin.x + g.screen.x, y0 = origin.y + g.screen.y;
    const float x1 = x0 + g.screen.width, y1 = y0 + g.screen.height;
    const cv::Rect2f& t = g.atlas_uv;
    const GlyphVertex tl{x0, y0, t.x, t.y, c[0], c[1], c[2], c[3]};
    const GlyphVertex tr{x1, y0, t.x + t.width, t.y, c[0], c[1], c[2], c[3]};
    const GlyphVertex br{x1, y1, t.x + t.width, t.y + t.height, c[0], c[1], c[2], c[3]};
    const GlyphVertex bl{x0, y1, t.x, t.y + t.height, c[0], c[1], c[2], c[3]};
    placed.vertices.insert(placed.vertices.end(), {tl, tr, br, tl, br, bl});
  }
  placed.atlas_generation = text.atlas_generation;
  syncAtlas();
}

uint64_t TextRenderer::atlasGeneration() const { return font_->atlas().generation(); }

void TextRenderer::syncAtlas() {
  GlyphAtlas& atlas = font_->atlas();
  if (atlas.revision() == atlas_revision_) return;
  const cv::Mat& page = atlas.page(0);
  if (!atlas_) {
    atlas_ = gl::Texture::create2D(GL_R8, page.cols, page.rows);
    atlas_.setFilter(GL_LINEAR, GL_LINEAR);
    atlas_.setWrap(GL_CLAMP_TO_EDGE, GL_CLAMP_TO_EDGE);
    atlas_.bind(0);
    atlas_.upload(GL_RED, GL_UNSIGNED_BYTE, page.data, page.step[0]);
  } else {
    const cv::Rect dirty = atlas.dirtyRect(0);
    if (dirty.area() > 0) {
      atlas_.bind(0);
      const cv::Mat roi = page(dirty);
      atlas_.upload(dirty.x, dirty.y, dirty.width, dirty.height, GL_RED, GL_UNSIGNED_BYTE,
                    roi.data, roi.step[0]);
    }
  }
  atlas.markClean();
  atlas_revision_ = atlas.revision();
}

void TextRenderer::draw(const Placed& placed, cv::Size viewport) {
  if (placed.vertices.empty()) return;
  vbo_.setData(GL_ARRAY_BUFFER, placed.vertices.size() * sizeof(GlyphVertex),
               placed.vertices.data(), GL_STREAM_DRAW);
  program_.use();
  glUniform2f(program_.uniform("u_viewport"), static_cast<float>(viewport.width),
              static_cast<float>(viewport.height));
  atlas_.bind(0);
  glUniform1i(program_.uniform("u_atlas"), 0);
  vao_.bind();
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(placed.vertices.size()));
  glBindVertexArray(0);
}

}  // namespace lapar
