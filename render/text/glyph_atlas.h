#pragma once
// GlyphAtlas: 8-bit coverage images (glyphs) packed into square single-channel pages, CPU side.
// The compositor mirrors each page in a GL_R8 texture and re-uploads only what changed:
//   for each page p: if p is new, upload it whole; else upload dirtyRect(p) (a ROI of page(p));
//   then markClean().
// Slots never move: a slot stays valid until clear(), which bumps generation(). Pages are added
// up to max_pages; when they are all full, add() returns nothing and the owner (Font) clears.
// Row ("shelf") packing with a 1-pixel empty gutter so linear filtering never bleeds.
// Not thread-safe; knows nothing about fonts or GL.

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <vector>

namespace lapar {

class GlyphAtlas {
 public:
  struct Slot {
    int page = 0;
    cv::Rect rect;  // the image's pixels in the page (empty for an empty image)
  };

  // Throws lapar::Error for page_size < 16 or max_pages < 1.
  explicit GlyphAtlas(int page_size = 1024, int max_pages = 8);

  // Copies `image` (CV_8UC1) into free space. Empty images get an empty slot and no space.
  // Returns nothing when every allowed page is full; throws lapar::Error when the image is
  // larger than a page.
  std::optional<Slot> add(const cv::Mat& image);
  // Empties every page (keeps one); every Slot handed out so far becomes invalid.
  void clear();

  int pageSize() const { return page_size_; }
  int maxPages() const { return max_pages_; }
  int pageCount() const { return static_cast<int>(pages_.size()); }
  const cv::Mat& page(int index) const { return pages_.at(index).pixels; }
  // The slot's rectangle in 0..1 texture coordinates of its page.
  cv::Rect2f uv(const Slot& slot) const;

  // Bumps whenever any page's pixels change (a glyph added, a page added, a clear).
  uint64_t revision() const { return revision_; }
  // Bumps on clear(): slots (and layouts holding their uvs) from before are invalid.
  uint64_t generation() const { return generation_; }
  // The part of `page` changed since the last markClean(); empty when unchanged.
  cv::Rect dirtyRect(int page) const { return pages_.at(page).dirty; }
  void markClean();

 private:
  struct Page {
    cv::Mat pixels;  // CV_8UC1, page_size_ square
    cv::Rect dirty;
    int cursor_x = 0, row_y = 0, row_height = 0;
  };
  bool place(Page& page, cv::Size size, cv::Point* at) const;
  void addPage();

  int page_size_;
  int max_pages_;
  std::vector<Page> pages_;
  uint64_t revision_ = 0;
  uint64_t generation_ = 0;
};

}  // namespace lapar
