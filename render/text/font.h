#pragma once
// Font: text layout for the compositor, CPU side. A FreeType face found through fontconfig (or
// a font file), glyphs rasterised hinted and anti-aliased per (glyph, integer pixel size) into
// a GlyphAtlas, and layout: UTF-8 (invalid bytes become U+FFFD), kerning, '\n' line breaks,
// line height from the face, left / centre / right alignment; missing glyphs draw the font's
// .notdef box.
//
// Expected usage, on the GL thread:
//   auto font = Font::open("DejaVu Sans");
//   TextLayout text = font->layout(item.utf8, item.size_px * scale, item.align);
//   upload what font->atlas() says changed, then markClean(); draw one textured quad per
//   GlyphQuad at position + quad.screen, sampling page quad.page at quad.atlas_uv.
// A layout stays valid until the atlas generation changes (it can on any later layout()), so
// lay out and draw in the same frame.
// Does NOT draw, shape complex scripts (no HarfBuzz: no ligatures, no right-to-left), or fall
// back to other fonts for missing glyphs. Not thread-safe.

#include <cstdint>
#include <memory>
#include <opencv2/core/types.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "lesson/draw/draw_list.h"
#include "render/text/glyph_atlas.h"

namespace lapar {

// UTF-8 to code points. Each maximal ill-formed subsequence (Unicode 15, 3.9 "U+FFFD
// substitution of maximal subparts": overlongs, surrogates, > U+10FFFF, truncation, stray
// continuation bytes) becomes one U+FFFD.
std::u32string decodeUtf8(std::string_view utf8);

struct GlyphQuad {
  // Pixels, relative to the layout origin: x = 0 is the left edge (kLeft), centre (kCenter) or
  // right edge (kRight) of the text box; y = 0 its top; y down. Whole pixels at integer sizes.
  cv::Rect2f screen;
  cv::Rect2f atlas_uv;  // 0..1 in atlas page `page`
  int page = 0;
  char32_t codepoint = 0;
  uint32_t glyph_index = 0;  // 0 = the font's .notdef box
};

struct TextLayout {
  std::vector<GlyphQuad> glyphs;  // only glyphs with ink (no spaces)
  cv::Rect2f bounds;              // the text box: union of line boxes (advance x line height)
  cv::Rect2f ink_bounds;          // union of the glyph quads
  float line_height_px = 0;
  float ascender_px = 0;  // baseline of the first line, from the top
  int line_count = 0;
  uint64_t atlas_generation = 0;  // the atlas generation these uvs belong to
};

// One 2048 px page (4 MiB) holds a few thousand glyphs at HUD sizes; when it is full the atlas
// starts afresh (generation bump) instead of growing, so a compositor needs one texture. Allow
// more pages to keep glyphs longer (GlyphQuad::page then says which texture to sample).
struct FontOptions {
  int atlas_page_size = 2048;
  int atlas_max_pages = 1;
};

class Font {
 public:
  // `family_or_path`: a fontconfig family ("DejaVu Sans", also "DejaVu Sans:bold") or a font
  // file path. Throws lapar::Error naming the family when fontconfig has no font of that family
  // (its fallback substitutes are refused: text must not silently change face), or naming the
  // file when FreeType cannot open it.
  static std::unique_ptr<Font> open(const std::string& family_or_path = "DejaVu Sans",
                                    const FontOptions& options = {});
  ~Font();
  Font(const Font&) = delete;
  Font& operator=(const Font&) = delete;

  // Lays out `utf8` at `size_px` (em size; rounded to whole pixels for rasterising, capped at
  // 256 px and scaled beyond). Adds missing glyphs to the atlas. Throws lapar::Error when one
  // text needs more than the whole atlas.
  TextLayout layout(std::string_view utf8, float size_px, TextAlign align = TextAlign::kLeft);
  float lineHeight(float size_px);

  const GlyphAtlas& atlas() const;
  GlyphAtlas& atlas();  // for markClean() after uploading

  const std::string& family() const;  // the face's family name, e.g. "DejaVu Sans"
  const std::string& path() const;    // the font file

 private:
  struct Impl;
  explicit Font(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace lapar
