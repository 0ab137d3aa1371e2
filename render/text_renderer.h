#pragma once
// TextRenderer: draws TextItems with a FreeType glyph atlas (render/font.h): lays the text out
// at the output's scale, keeps the atlas texture in step with the atlas image, and draws all
// glyphs of an item in one call. Used by the Compositor.

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/matx.hpp>
#include <opencv2/core/types.hpp>

#include "lesson/draw_list.h"
#include "render/gl_objects.h"

namespace lapar {

class Font;

class TextRenderer {
 public:
  explicit TextRenderer(const std::string& font_family_or_path);
  ~TextRenderer();

  struct GlyphVertex {
    float x, y, u, v;
  };
  // A laid-out item in output pixels: glyph triangles and the box (text bounds plus padding).
  struct Placed {
    std::vector<GlyphVertex> vertices;
    cv::Rect2f box;
  };
  // `position` is the item's anchor already mapped to output pixels; `scale` maps frame pixels
  // to output pixels (sizes and padding grow with it).
  Placed layout(const TextItem& item, cv::Point2f position, float scale);
  void draw(const Placed& placed, cv::Vec4f premultiplied_color, cv::Size viewport);

 private:
  void syncAtlas();
  std::unique_ptr<Font> font_;
  gl::Program program_;
  gl::VertexArray vao_;
  gl::Buffer vbo_;
  gl::Texture atlas_;
  uint64_t atlas_revision_ = ~0ull;
};

}  // namespace lapar
