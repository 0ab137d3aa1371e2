// Text, CPU side: font discovery, UTF-8, layout metrics, kerning, alignment, the glyph atlas,
// and a rendered PNG (test-scratch/FontRender/text.png) to look at. No GL needed.

#include "render/text/font.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <random>

#include "media/error.h"
#include "render/gl/gl_objects.h"
#include "tests/render/gl_test.h"
#include "tests/support/test_support.h"

namespace lapar {
namespace {

constexpr const char* kDejaVuFile = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

Font& dejaVu() {
  static std::unique_ptr<Font> font = Font::open("DejaVu Sans");
  return *font;
}

// Draws a layout's glyphs from the atlas into a CV_8UC1 image at `origin` (max blend), the way
// the compositor's shader will: one quad per glyph, 1:1 texels at integer sizes.
void blit(const TextLayout& layout, const GlyphAtlas& atlas, cv::Point origin, cv::Mat& out) {
  const float s = static_cast<float>(atlas.pageSize());
  for (const GlyphQuad& q : layout.glyphs) {
    const cv::Rect src(cvRound(q.atlas_uv.x * s), cvRound(q.atlas_uv.y * s),
                       cvRound(q.atlas_uv.width * s), cvRound(q.atlas_uv.height * s));
    const cv::Rect dst(cvRound(q.screen.x) + origin.x, cvRound(q.screen.y) + origin.y, src.width,
                       src.height);
    cv::Mat target = out(dst);
    cv::max(target, atlas.page(q.page)(src), target);
  }
}

TEST(Utf8, DecodesWellFormedText) {
  EXPECT_EQ(decodeUtf8("A\xC3\xA9\xE2\x86\x92\xF0\x9F\x98\x80"), U"A\u00E9\u2192\U0001F600");
  EXPECT_EQ(decodeUtf8(""), U"");
  EXPECT_EQ(decodeUtf8(std::string_view("a\0b", 3)), std::u32string(U"a\0b", 3));
}

TEST(Utf8, IllFormedBytesBecomeOneReplacementPerMaximalSubpart) {
  const char32_t r = U'\uFFFD';
  EXPECT_EQ(decodeUtf8("\xFF"), std::u32string(1, r));
  EXPECT_EQ(decodeUtf8("a\x80z"), (std::u32string{U'a', r, U'z'}));         // stray continuation
  EXPECT_EQ(decodeUtf8("\xC3"), std::u32string(1, r));                      // truncated at end
  EXPECT_EQ(decodeUtf8("\xE2\x86z"), (std::u32string{r, U'z'}));            // truncated 3-byte
  EXPECT_EQ(decodeUtf8("\xC0\xAF"), (std::u32string{r, r}));                // overlong '/'
  EXPECT_EQ(decodeUtf8("\xE0\x80\xAF"), (std::u32string{r, r, r}));         // overlong 3-byte
  EXPECT_EQ(decodeUtf8("\xED\xA0\x80"), (std::u32string{r, r, r}));         // surrogate D800
  EXPECT_EQ(decodeUtf8("\xF4\x90\x80\x80"), (std::u32string{r, r, r, r}));  // > U+10FFFF
  EXPECT_EQ(decodeUtf8("\xF0\x9F\x98"), std::u32string(1, r));              // truncated 4-byte
}

TEST(Utf8, RandomBytesNeverCrashAndGiveValidCodePoints) {
  std::mt19937 rng(1234);
  std::uniform_int_distribution<int> byte(0, 255), length(0, 40);
  for (int i = 0; i < 20000; ++i) {
    std::string s(length(rng), '\0');
    for (char& c : s) c = static_cast<char>(byte(rng));
    for (char32_t cp : decodeUtf8(s)) {
      ASSERT_LE(cp, 0x10FFFFu);
      ASSERT_FALSE(cp >= 0xD800 && cp <= 0xDFFF);
    }
  }
}

TEST(Font, FindsDejaVuSansThroughFontconfig) {
  EXPECT_EQ(dejaVu().family(), "DejaVu Sans");
  EXPECT_NE(dejaVu().path().find("DejaVuSans.ttf"), std::string::npos) << dejaVu().path();
}

TEST(Font, OpensAnExplicitFile) {
  auto font = Font::open(kDejaVuFile);
  EXPECT_EQ(font->family(), "DejaVu Sans");
  EXPECT_EQ(font->path(), kDejaVuFile);
}

TEST(Font, UnknownFamilyIsAnErrorNamingIt) {
  try {
    Font::open("No Such Family Xyzzy");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no font of family 'No Such Family Xyzzy'"),
              std::string::npos)
        << e.what();
  }
}

TEST(Font, MissingFileIsAnErrorNamingIt) {
  try {
    Font::open("/nonexistent/fonts/Missing.ttf");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "font file '/nonexistent/fonts/Missing.ttf' does not exist");
  }
}

TEST(Font, HelloGrowsWithSize) {
  float previous = 0;
  for (float size : {8.0f, 12.0f, 24.0f, 48.0f, 96.0f}) {
    const TextLayout layout = dejaVu().layout("Hello", size);
    EXPECT_EQ(layout.glyphs.size(), 5u);
    EXPECT_GT(layout.bounds.width, previous) << size;
    // DejaVu Sans "Hello" is about 2.5 em wide; hinting moves it a little at small sizes.
    EXPECT_NEAR(layout.bounds.width / size, 2.55, 0.35) << size;
    previous = layout.bounds.width;
  }
}

TEST(Font, KerningPullsAVTogether) {
  for (float size : {24.0f, 64.0f}) {
    const float a = dejaVu().layout("A", size).bounds.width;
    const float v = dejaVu().layout("V", size).bounds.width;
    const float av = dejaVu().layout("AV", size).bounds.width;
    EXPECT_LT(av, a + v) << size;
    EXPECT_FLOAT_EQ(dejaVu().layout("HH", size).bounds.width,
                    2 * dejaVu().layout("H", size).bounds.width);
  }
}

TEST(Font, LinesStackByTheLineHeight) {
  const TextLayout one = dejaVu().layout("Hello", 24);
  const TextLayout three = dejaVu().layout("Hello\nWide world\n!", 24);
  EXPECT_EQ(one.line_count, 1);
  EXPECT_EQ(three.line_count, 3);
  EXPECT_FLOAT_EQ(three.line_height_px, dejaVu().lineHeight(24));
  EXPECT_NEAR(three.line_height_px, 24 * 1.164, 1.0);  // DejaVu: ascender + descender + gap
  EXPECT_FLOAT_EQ(three.bounds.height, 3 * three.line_height_px);
  EXPECT_FLOAT_EQ(three.bounds.width, dejaVu().layout("Wide world", 24).bounds.width);
  EXPECT_EQ(three.bounds.x, 0);
  EXPECT_EQ(three.bounds.y, 0);
  // 'H' sits on the first baseline, '!' on the third.
  const GlyphQuad& h = three.glyphs.front();
  const GlyphQuad& bang = three.glyphs.back();
  EXPECT_FLOAT_EQ(bang.screen.br().y - h.screen.br().y, 2 * three.line_height_px);
  EXPECT_NEAR(h.screen.br().y, three.ascender_px, 0.01);
}

TEST(Font, AlignsAroundTheOrigin) {
  const std::string text = "short\nmuch longer line";
  const TextLayout left = dejaVu().layout(text, 20, TextAlign::kLeft);
  const TextLayout centre = dejaVu().layout(text, 20, TextAlign::kCenter);
  const TextLayout right = dejaVu().layout(text, 20, TextAlign::kRight);
  EXPECT_EQ(left.bounds.x, 0);
  EXPECT_NEAR(centre.bounds.x + centre.bounds.width / 2, 0, 1.0);
  EXPECT_FLOAT_EQ(right.bounds.br().x, 0);
  EXPECT_FLOAT_EQ(left.bounds.width, right.bounds.width);
  // The short line's first glyph moves right by (long - short) for kRight.
  const float short_width = dejaVu().layout("short", 20).bounds.width;
  EXPECT_FLOAT_EQ(right.glyphs[0].screen.x - left.glyphs[0].screen.x, -short_width);
}

TEST(Font, NonAsciiTextGivesOneGlyphPerCharacter) {
  const TextLayout layout = dejaVu().layout("\xC3\xA9\xC3\xBC\xCE\xBC\xE2\x86\x92", 24);  // éüμ→
  ASSERT_EQ(layout.glyphs.size(), 4u);
  EXPECT_EQ(layout.glyphs[0].codepoint, U'\u00E9');
  EXPECT_EQ(layout.glyphs[1].codepoint, U'\u00FC');
  EXPECT_EQ(layout.glyphs[2].codepoint, U'\u03BC');
  EXPECT_EQ(layout.glyphs[3].codepoint, U'\u2192');
  for (const GlyphQuad& q : layout.glyphs) EXPECT_NE(q.glyph_index, 0u) << "DejaVu has them all";
}

TEST(Font, InvalidUtf8DrawsReplacementGlyphs) {
  const TextLayout layout = dejaVu().layout("a\xFF\xC3z", 24);
  ASSERT_EQ(layout.glyphs.size(), 4u);
  EXPECT_EQ(layout.glyphs[1].codepoint, U'\uFFFD');
  EXPECT_EQ(layout.glyphs[2].codepoint, U'\uFFFD');
  EXPECT_NE(layout.glyphs[1].glyph_index, 0u) << "DejaVu has U+FFFD";
}

TEST(Font, MissingGlyphDrawsNotdefBox) {
  const TextLayout layout = dejaVu().layout("\xF3\xA0\x80\x81", 24);  // U+E0001, a tag char
  ASSERT_EQ(layout.glyphs.size(), 1u);
  EXPECT_EQ(layout.glyphs[0].glyph_index, 0u);
  EXPECT_GT(layout.glyphs[0].screen.area(), 50) << ".notdef is a visible box";
}

TEST(Font, SpacesAdvanceWithoutQuads) {
  const TextLayout layout = dejaVu().layout("a b", 24);
  EXPECT_EQ(layout.glyphs.size(), 2u);
  EXPECT_GT(layout.glyphs[1].screen.x - layout.glyphs[0].screen.br().x, 4);
  EXPECT_EQ(dejaVu().layout("", 24).line_count, 0);
  EXPECT_TRUE(dejaVu().layout("", 24).glyphs.empty());
}

TEST(Font, QuadsMapTexelsOneToOne) {
  const TextLayout layout = dejaVu().layout("Quad", 31);
  const float s = static_cast<float>(dejaVu().atlas().pageSize());
  for (const GlyphQuad& q : layout.glyphs) {
    EXPECT_FLOAT_EQ(q.screen.x, std::round(q.screen.x));
    EXPECT_FLOAT_EQ(q.screen.y, std::round(q.screen.y));
    EXPECT_NEAR(q.screen.width, q.atlas_uv.width * s, 1e-3);
    EXPECT_NEAR(q.screen.height, q.atlas_uv.height * s, 1e-3);
  }
}

TEST(Font, HugeSizesScaleTheCappedRaster) {
  const TextLayout layout = dejaVu().layout("H", 1024);
  ASSERT_EQ(layout.glyphs.size(), 1u);
  EXPECT_NEAR(layout.line_height_px, 1024 * 1.164, 4);
  const float page = static_cast<float>(dejaVu().atlas().pageSize());
  EXPECT_NEAR(layout.glyphs[0].screen.height, 4 * layout.glyphs[0].atlas_uv.height * page, 1e-2)
      << "rasterised at 256 px, drawn 4x";
}

TEST(GlyphAtlas, ReusesGlyphsAndTracksWhatChanged) {
  auto font = Font::open("DejaVu Sans");
  GlyphAtlas& atlas = font->atlas();
  EXPECT_FALSE(atlas.dirtyRect(0).empty()) << "a new page uploads whole";
  atlas.markClean();
  const TextLayout first = font->layout("Hello", 24);
  const uint64_t revision = atlas.revision();
  const cv::Rect dirty = atlas.dirtyRect(0);
  for (const GlyphQuad& q : first.glyphs) {
    const float size = static_cast<float>(atlas.pageSize());
    const cv::Rect2f px(q.atlas_uv.x * size, q.atlas_uv.y * size, q.atlas_uv.width * size,
                        q.atlas_uv.height * size);
    EXPECT_EQ((cv::Rect2f(dirty) & px).area(), px.area()) << "dirty rect covers every new glyph";
  }
  atlas.markClean();
  const TextLayout second = font->layout("Hello", 24);
  EXPECT_EQ(atlas.revision(), revision) << "the same text must not touch the atlas";
  EXPECT_TRUE(atlas.dirtyRect(0).empty());
  EXPECT_EQ(second.glyphs[0].atlas_uv, first.glyphs[0].atlas_uv);
  font->layout("lo Hell", 24);
  EXPECT_EQ(atlas.revision(), revision) << "same glyphs, same size";
  font->layout("Hello", 25);
  EXPECT_GT(atlas.revision(), revision) << "another size rasterises anew";
}

TEST(GlyphAtlas, AddsPagesThenStartsAfreshWhenFull) {
  FontOptions options;
  options.atlas_page_size = 64;
  options.atlas_max_pages = 2;
  auto font = Font::open("DejaVu Sans", options);
  const uint64_t generation = font->atlas().generation();
  font->layout("ABCD", 30);  // ~4 glyphs of ~20x22: one page
  EXPECT_EQ(font->atlas().pageCount(), 1);
  font->layout("EFGH", 30);
  EXPECT_EQ(font->atlas().pageCount(), 2);
  EXPECT_EQ(font->atlas().generation(), generation);
  const TextLayout after = font->layout("IJKLMN", 30);  // no room left: cleared, laid out again
  EXPECT_GT(font->atlas().generation(), generation);
  EXPECT_EQ(after.atlas_generation, font->atlas().generation());
  cv::Mat canvas = cv::Mat::zeros(60, 200, CV_8UC1);
  blit(after, font->atlas(), {4, 4}, canvas);
  for (const GlyphQuad& q : after.glyphs) {
    const cv::Rect r(cvRound(q.screen.x) + 4, cvRound(q.screen.y) + 4, cvRound(q.screen.width),
                     cvRound(q.screen.height));
    EXPECT_GT(cv::countNonZero(canvas(r)), 10) << "glyph " << static_cast<int>(q.codepoint);
  }
}

TEST(GlyphAtlas, TextLargerThanTheWholeAtlasIsAnError) {
  FontOptions options;
  options.atlas_page_size = 64;
  options.atlas_max_pages = 1;
  auto font = Font::open("DejaVu Sans", options);
  try {
    font->layout("ABCDEFGHIJKLMNOP", 30);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("need more than the whole glyph atlas (1 pages of 64"),
              std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(font->layout("AB", 30)) << "the font still works afterwards";
}

TEST(GlyphAtlas, GlyphLargerThanAPageIsAnError) {
  GlyphAtlas atlas(32, 4);
  EXPECT_THROW(atlas.add(cv::Mat(40, 10, CV_8UC1, cv::Scalar(255))), Error);
  EXPECT_TRUE(atlas.add(cv::Mat(10, 10, CV_8UC1, cv::Scalar(255))).has_value());
}

using FontGlTest = test::GlTest;

// The compositor's path: mirror the atlas page in a GL_R8 texture, then upload only the dirty
// rectangle (a ROI with the page's row stride, odd widths included) after new glyphs appear.
TEST_F(FontGlTest, AtlasDirtyRectanglesKeepAnR8TextureInStep) {
  FontOptions options;
  options.atlas_page_size = 256;
  auto font = Font::open("DejaVu Sans", options);
  GlyphAtlas& atlas = font->atlas();
  gl::Texture texture = gl::Texture::create2D(GL_R8, atlas.pageSize(), atlas.pageSize());
  auto sync = [&] {
    const cv::Rect r = atlas.dirtyRect(0);
    if (r.empty()) return;
    const cv::Mat& page = atlas.page(0);
    texture.upload(r.x, r.y, r.width, r.height, GL_RED, GL_UNSIGNED_BYTE, page.ptr(r.y, r.x),
                   page.step);
    atlas.markClean();
  };
  sync();
  font->layout("Hello", 17);
  sync();
  font->layout("jumpy Wax", 23);
  sync();
  cv::Mat read(atlas.pageSize(), atlas.pageSize(), CV_8UC1);
  texture.bind(0);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glGetTexImage(GL_TEXTURE_2D, 0, GL_RED, GL_UNSIGNED_BYTE, read.data);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  EXPECT_EQ(cv::countNonZero(read != atlas.page(0)), 0);
  EXPECT_GT(cv::countNonZero(read), 500);
}

TEST(FontRender, WritesAPngToLookAt) {
  auto font = Font::open("DejaVu Sans");
  const std::string text =
      "Hello, lapar! AV Wa To\n"
      "\xC3\xA9\xC3\xBC\xCE\xBC\xE2\x86\x92 \xC2\xBD \xE2\x9C\x93 bad:\xFF "
      "none:\xF3\xA0\x80\x81\n"  // éüμ→ ½ ✓, FFFD, notdef
      "centred, 3 lines";
  cv::Mat canvas = cv::Mat::zeros(200, 560, CV_8UC1);
  const TextLayout layout = font->layout(text, 28, TextAlign::kCenter);
  const cv::Point origin(280, 10);
  blit(layout, font->atlas(), origin, canvas);
  const TextLayout small = font->layout("small 11 px text, kerning: AVAVA WAWA", 11);
  blit(small, font->atlas(), {8, 170}, canvas);
  // Ink only inside the layout's ink bounds.
  cv::Mat outside = canvas.clone();
  cv::Rect ink(cvFloor(layout.ink_bounds.x) + origin.x, cvFloor(layout.ink_bounds.y) + origin.y,
               cvCeil(layout.ink_bounds.width) + 1, cvCeil(layout.ink_bounds.height) + 1);
  outside(ink).setTo(0);
  outside(cv::Rect(0, 165, 560, 35)).setTo(0);
  EXPECT_EQ(cv::countNonZero(outside), 0);
  EXPECT_GT(cv::countNonZero(canvas(ink)), 1000);
  const auto path = test::scratchDir("FontRender") / "text.png";
  ASSERT_TRUE(cv::imwrite(path.string(), canvas));
  std::printf("wrote %s\n", path.c_str());
}

}  // namespace
}  // namespace lapar
