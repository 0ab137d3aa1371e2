#pragma once
// TextRenderer: draws TextItems with a FreeType glyph atlas (render/text/font.h): lays the text out
// at the output's scale, keeps the atlas texture in step with the atlas image, and draws the
// glyphs of any number of items in one call (colour is per vertex). Used by the Compositor.

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/matx.hpp>
#include <opencv2/core/types.hpp>

#include "lesson/draw/draw_list.h"
#include "render/gl/gl_objects.h"

namespace lapar {

class Font;

class TextRenderer {
 public:
  explicit TextRenderer(const std::string& font_family_or_path);
  ~TextRenderer();

  struct GlyphVertex {
    float x, y, u, v;
    float r, g, b, a;  // premultiplied
  };
  // A laid-out item in output pixels: glyph triangles and the box (text bounds plus padding).
  struct Placed {
    std::vector<GlyphVertex> vertices;
    cv::Rect2f box;
    uint64_t atlas_generation = 0;  // the glyphs' atlas uvs are valid for this generation only
  };
  // `position` is the item's anchor already mapped to output pixels; `scale` maps frame pixels
  // to output pixels (sizes and padding grow with it). Appends the glyphs to `placed`.
  void layout(const TextItem& item, cv::Point2f position, float scale, Placed& placed);
  // The atlas generation now: a Placed from an older one must be laid out again.
  uint64_t atlasGeneration() const;
  void draw(const Placed& placed, cv::Size viewport);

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
