#include "render/text/glyph_atlas.h"

#include <string>

#include "media/error.h"

namespace lapar {
namespace {
constexpr int kGutter = 1;  // empty pixels right of and below every image
}

GlyphAtlas::GlyphAtlas(int page_size, int max_pages)
    : page_size_(page_size), max_pages_(max_pages) {
  if (page_size < 16 || max_pages < 1)
    throw Error("GlyphAtlas: page size " + std::to_string(page_size) + " and max pages " +
                std::to_string(max_pages) + " are too small");
  addPage();
}

void GlyphAtlas::addPage() {
  Page page;
  page.pixels = cv::Mat::zeros(page_size_, page_size_, CV_8UC1);
  page.dirty = cv::Rect(0, 0, page_size_, page_size_);  // a new page uploads whole
  pages_.push_back(std::move(page));
  ++revision_;
}

// Finds room in `page` for `size` (plus gutter), advancing its rows; false when full.
bool GlyphAtlas::place(Page& page, cv::Size size, cv::Point* at) const {
  const int w = size.width + kGutter, h = size.height + kGutter;
  if (page.cursor_x + w > page_size_) {  // next row
    page.row_y += page.row_height;
    page.cursor_x = 0;
    page.row_height = 0;
  }
  if (page.row_y + h > page_size_) return false;
  *at = cv::Point(page.cursor_x, page.row_y);
  page.cursor_x += w;
  page.row_height = std::max(page.row_height, h);
  return true;
}

std::optional<GlyphAtlas::Slot> GlyphAtlas::add(const cv::Mat& image) {
  if (image.empty()) return Slot{};
  if (image.type() != CV_8UC1) throw Error("GlyphAtlas::add: image is not CV_8UC1");
  if (image.cols + kGutter > page_size_ || image.rows + kGutter > page_size_)
    throw Error("GlyphAtlas::add: a " + std::to_string(image.cols) + "x" +
                std::to_string(image.rows) + " glyph does not fit a " + std::to_string(page_size_) +
                " pixel atlas page");
  cv::Point at;
  int index = pageCount() - 1;  // only the newest page has room; older ones filled up
  // A tall glyph may end a page whose rows still fit shorter ones; that waste is accepted.
  if (!place(pages_[index], image.size(), &at)) {
    if (pageCount() == max_pages_) return std::nullopt;
    addPage();
    index = pageCount() - 1;
    if (!place(pages_[index], image.size(), &at)) return std::nullopt;
  }
  Page& page = pages_[index];
  const cv::Rect rect(at, image.size());
  image.copyTo(page.pixels(rect));
  page.dirty = page.dirty.empty() ? rect : (page.dirty | rect);
  ++revision_;
  return Slot{index, rect};
}

void GlyphAtlas::clear() {
  pages_.clear();
  addPage();
  ++generation_;
}

cv::Rect2f GlyphAtlas::uv(const Slot& slot) const {
  const float s = static_cast<float>(page_size_);
  return {slot.rect.x / s, slot.rect.y / s, slot.rect.width / s, slot.rect.height / s};
}

void GlyphAtlas::markClean() {
  for (Page& page : pages_) page.dirty = cv::Rect();
}

}  // namespace lapar
