#include "render/text/font.h"

#include <fontconfig/fontconfig.h>
#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <unordered_map>

#include "media/error.h"

namespace lapar {

// ---- UTF-8 ----

std::u32string decodeUtf8(std::string_view s) {
  std::u32string out;
  out.reserve(s.size());
  size_t i = 0;
  while (i < s.size()) {
    const auto lead = static_cast<uint8_t>(s[i]);
    if (lead < 0x80) {
      out += static_cast<char32_t>(lead);
      ++i;
      continue;
    }
    // Unicode table 3-7: the lead byte fixes the length and the range of the second byte.
    int need = 0;
    char32_t cp = 0;
    uint8_t lo = 0x80, hi = 0xBF;
    if (lead >= 0xC2 && lead <= 0xDF) {
      need = 1, cp = lead & 0x1F;
    } else if (lead >= 0xE0 && lead <= 0xEF) {
      need = 2, cp = lead & 0x0F;
      if (lead == 0xE0) lo = 0xA0;  // overlong
      if (lead == 0xED) hi = 0x9F;  // surrogates
    } else if (lead >= 0xF0 && lead <= 0xF4) {
      need = 3, cp = lead & 0x07;
      if (lead == 0xF0) lo = 0x90;  // overlong
      if (lead == 0xF4) hi = 0x8F;  // above U+10FFFF
    } else {
      out += U'\uFFFD';  // continuation byte, C0/C1, F5..FF
      ++i;
      continue;
    }
    size_t j = i + 1;
    bool ok = true;
    for (int k = 0; k < need; ++k, ++j) {
      const auto c = j < s.size() ? static_cast<uint8_t>(s[j]) : 0;
      if (j >= s.size() || c < (k == 0 ? lo : 0x80) || c > (k == 0 ? hi : 0xBF)) {
        ok = false;  // bytes i..j-1 are the maximal subpart; s[j] starts afresh
        break;
      }
      cp = (cp << 6) | (c & 0x3F);
    }
    out += ok ? cp : U'\uFFFD';
    i = j;
  }
  return out;
}

// ---- font discovery ----

namespace {

constexpr int kMaxRasterPx = 256;  // larger text scales this raster up

std::string ftError(FT_Error error) {
  const char* text = FT_Error_String(error);
  return (text != nullptr ? std::string(text) : "FreeType error") + " (" + std::to_string(error) +
         ")";
}

bool looksLikePath(const std::string& s) {
  const auto ext = std::filesystem::path(s).extension().string();
  return s.find('/') != std::string::npos || ext == ".ttf" || ext == ".otf" || ext == ".ttc";
}

struct FoundFont {
  std::string path;
  int index = 0;
};

// fontconfig's best match for `pattern_text`, refusing substitutes of another family.
FoundFont findWithFontconfig(const std::string& pattern_text) {
  // A private config: no global fontconfig state to leak or share between threads.
  FcConfig* config = FcInitLoadConfigAndFonts();
  if (config == nullptr) throw Error("fontconfig: cannot load its configuration");
  FcPattern* pattern = FcNameParse(reinterpret_cast<const FcChar8*>(pattern_text.c_str()));
  FcChar8* wanted = nullptr;
  std::string family;
  if (pattern != nullptr && FcPatternGetString(pattern, FC_FAMILY, 0, &wanted) == FcResultMatch)
    family = reinterpret_cast<const char*>(wanted);
  FoundFont found;
  std::string closest;
  if (pattern != nullptr) {
    FcConfigSubstitute(config, pattern, FcMatchPattern);
    FcDefaultSubstitute(pattern);
    FcResult result = FcResultNoMatch;
    FcPattern* match = FcFontMatch(config, pattern, &result);
    if (match != nullptr) {
      bool same_family = family.empty();
      FcChar8* value = nullptr;
      for (int n = 0; FcPatternGetString(match, FC_FAMILY, n, &value) == FcResultMatch; ++n) {
        if (n == 0) closest = reinterpret_cast<const char*>(value);
        if (FcStrCmpIgnoreCase(value, reinterpret_cast<const FcChar8*>(family.c_str())) == 0)
          same_family = true;
      }
      FcChar8* file = nullptr;
      if (same_family && FcPatternGetString(match, FC_FILE, 0, &file) == FcResultMatch) {
        found.path = reinterpret_cast<const char*>(file);
        FcPatternGetInteger(match, FC_INDEX, 0, &found.index);
      }
      FcPatternDestroy(match);
    }
    FcPatternDestroy(pattern);
  }
  FcConfigDestroy(config);
  if (found.path.empty())
    throw Error("font '" + pattern_text + "': fontconfig has no font of family '" + family + "'" +
                (closest.empty() ? "" : " (its closest match is '" + closest + "')") +
                "; install it (DejaVu Sans: package fonts-dejavu-core) or give a font file");
  return found;
}

}  // namespace

// ---- Font ----

struct Font::Impl {
  struct Glyph {
    GlyphAtlas::Slot slot;
    int left = 0, top = 0;  // bitmap offset from the pen position on the baseline
    FT_Pos advance = 0;     // 26.6, hinted
  };

  FT_Library library = nullptr;
  FT_Face face = nullptr;
  std::string family;
  std::string path;
  GlyphAtlas atlas;
  std::unordered_map<uint64_t, Glyph> glyphs;  // (raster px << 32 | glyph index)
  int current_px = 0;

  explicit Impl(const FontOptions& options)
      : atlas(options.atlas_page_size, options.atlas_max_pages) {}
  ~Impl() {
    if (face != nullptr) FT_Done_Face(face);
    if (library != nullptr) FT_Done_FreeType(library);
  }

  void setPixelSize(int px) {
    if (px == current_px) return;
    const FT_Error error = FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(px));
    if (error)
      throw Error("font " + path + ": FT_Set_Pixel_Sizes(" + std::to_string(px) +
                  ") failed: " + ftError(error));
    current_px = px;
  }

  // The glyph at the current size, rasterised into the atlas on first use; nullptr when the
  // atlas is full.
  const Glyph* glyph(uint32_t index) {
    const uint64_t key = (static_cast<uint64_t>(current_px) << 32) | index;
    if (auto it = glyphs.find(key); it != glyphs.end()) return &it->second;
    FT_Error error = FT_Load_Glyph(face, index, FT_LOAD_DEFAULT | FT_LOAD_RENDER);
    if (error)
      throw Error("font " + path + ": FT_Load_Glyph(" + std::to_string(index) +
                  ") failed: " + ftError(error));
    const FT_GlyphSlot g = face->glyph;
    const FT_Bitmap& bitmap = g->bitmap;
    cv::Mat image;
    if (bitmap.width > 0 && bitmap.rows > 0) {
      if (bitmap.pixel_mode != FT_PIXEL_MODE_GRAY || bitmap.pitch <= 0)
        throw Error("font " + path + ": glyph " + std::to_string(index) +
                    " did not render as 8-bit grey");
      image = cv::Mat(static_cast<int>(bitmap.rows), static_cast<int>(bitmap.width), CV_8UC1,
                      bitmap.buffer, static_cast<size_t>(bitmap.pitch));
    }
    const std::optional<GlyphAtlas::Slot> slot = atlas.add(image);
    if (!slot) return nullptr;
    return &glyphs.emplace(key, Glyph{*slot, g->bitmap_left, g->bitmap_top, g->advance.x})
                .first->second;
  }

  bool tryLayout(const std::u32string& text, float size_px, TextAlign align, TextLayout* out);
};

Font::Font(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Font::~Font() = default;

std::unique_ptr<Font> Font::open(const std::string& family_or_path, const FontOptions& options) {
  FoundFont found;
  if (looksLikePath(family_or_path)) {
    if (!std::filesystem::is_regular_file(family_or_path))
      throw Error("font file '" + family_or_path + "' does not exist");
    found.path = family_or_path;
  } else {
    found = findWithFontconfig(family_or_path);
  }
  auto impl = std::make_unique<Impl>(options);
  impl->path = found.path;
  FT_Error error = FT_Init_FreeType(&impl->library);
  if (error) throw Error("FT_Init_FreeType failed: " + ftError(error));
  error = FT_New_Face(impl->library, found.path.c_str(), found.index, &impl->face);
  if (error) throw Error("font file '" + found.path + "': FT_New_Face failed: " + ftError(error));
  if (FT_Select_Charmap(impl->face, FT_ENCODING_UNICODE) != 0)
    throw Error("font file '" + found.path + "' has no Unicode character map");
  if (!FT_IS_SCALABLE(impl->face))
    throw Error("font file '" + found.path + "' is a bitmap font; lapar needs a scalable one");
  impl->family = impl->face->family_name != nullptr ? impl->face->family_name : "";
  return std::unique_ptr<Font>(new Font(std::move(impl)));
}

bool Font::Impl::tryLayout(const std::u32string& text, float size_px, TextAlign align,
                           TextLayout* out) {
  const int px = std::clamp(static_cast<int>(std::lround(size_px)), 1, kMaxRasterPx);
  const float scale = size_px > kMaxRasterPx ? size_px / kMaxRasterPx : 1.0f;
  setPixelSize(px);
  const float line_height = static_cast<float>(face->size->metrics.height) / 64.0f;
  const float ascender = static_cast<float>(face->size->metrics.ascender) / 64.0f;
  const bool kerning = FT_HAS_KERNING(face);
  const uint32_t space = FT_Get_Char_Index(face, U' ');

  struct Line {
    size_t first_glyph = 0;
    float width = 0;
  };
  std::vector<Line> lines;
  if (!text.empty()) lines.push_back({});
  FT_Pos pen = 0;
  uint32_t previous = 0;
  for (char32_t cp : text) {
    if (cp == U'\n') {
      lines.back().width = static_cast<float>(pen) / 64.0f;
      lines.push_back({out->glyphs.size(), 0});
      pen = 0, previous = 0;
      continue;
    }
    const bool tab = cp == U'\t';
    if (cp < 0x20 && !tab) continue;  // other control characters draw nothing
    const uint32_t index = tab ? space : FT_Get_Char_Index(face, cp);  // 0: .notdef
    if (kerning && previous != 0 && index != 0) {
      FT_Vector delta{};
      FT_Get_Kerning(face, previous, index, FT_KERNING_DEFAULT, &delta);
      pen += delta.x;
    }
    const Glyph* g = glyph(index);
    if (g == nullptr) return false;
    if (!g->slot.rect.empty()) {
      const float top = static_cast<float>(lines.size() - 1) * line_height + ascender;
      out->glyphs.push_back({cv::Rect2f(static_cast<float>(pen) / 64.0f + g->left, top - g->top,
                                        g->slot.rect.width, g->slot.rect.height),
                             atlas.uv(g->slot), g->slot.page, cp, index});
    }
    pen += tab ? 4 * g->advance : g->advance;
    previous = index;
  }
  if (!lines.empty()) lines.back().width = static_cast<float>(pen) / 64.0f;

  // Align each line, then scale beyond the raster cap.
  for (size_t i = 0; i < lines.size(); ++i) {
    const float w = lines[i].width;
    const float dx = align == TextAlign::kLeft     ? 0.0f
                     : align == TextAlign::kCenter ? -std::round(w / 2)
                                                   : -w;
    const size_t end = i + 1 < lines.size() ? lines[i + 1].first_glyph : out->glyphs.size();
    for (size_t q = lines[i].first_glyph; q < end; ++q) out->glyphs[q].screen.x += dx;
    const cv::Rect2f box(dx, static_cast<float>(i) * line_height, w, line_height);
    out->bounds = i == 0 ? box : (out->bounds | box);
  }
  for (size_t q = 0; q < out->glyphs.size(); ++q) {
    cv::Rect2f& r = out->glyphs[q].screen;
    r = cv::Rect2f(r.x * scale, r.y * scale, r.width * scale, r.height * scale);
    out->ink_bounds = q == 0 ? r : (out->ink_bounds | r);
  }
  const cv::Rect2f& b = out->bounds;
  out->bounds = cv::Rect2f(b.x * scale, b.y * scale, b.width * scale, b.height * scale);
  out->line_height_px = line_height * scale;
  out->ascender_px = ascender * scale;
  out->line_count = static_cast<int>(lines.size());
  out->atlas_generation = atlas.generation();
  return true;
}

TextLayout Font::layout(std::string_view utf8, float size_px, TextAlign align) {
  if (!(size_px > 0) || !std::isfinite(size_px))
    throw Error("Font::layout: size " + std::to_string(size_px) + " px is not positive");
  const std::u32string text = decodeUtf8(utf8);
  for (int attempt = 0; attempt < 2; ++attempt) {
    TextLayout layout;
    if (impl_->tryLayout(text, size_px, align, &layout)) return layout;
    // The atlas is full: start it afresh and lay this text out again, alone.
    impl_->atlas.clear();
    impl_->glyphs.clear();
  }
  throw Error("Font::layout: " + std::to_string(text.size()) + " characters at " +
              std::to_string(size_px) + " px need more than the whole glyph atlas (" +
              std::to_string(impl_->atlas.maxPages()) + " pages of " +
              std::to_string(impl_->atlas.pageSize()) + " px)");
}

float Font::lineHeight(float size_px) {
  const int px = std::clamp(static_cast<int>(std::lround(size_px)), 1, kMaxRasterPx);
  impl_->setPixelSize(px);
  const float scale = size_px > kMaxRasterPx ? size_px / kMaxRasterPx : 1.0f;
  return static_cast<float>(impl_->face->size->metrics.height) / 64.0f * scale;
}

const GlyphAtlas& Font::atlas() const { return impl_->atlas; }
GlyphAtlas& Font::atlas() { return impl_->atlas; }
const std::string& Font::family() const { return impl_->family; }
const std::string& Font::path() const { return impl_->path; }

}  // namespace lapar
