#pragma once
// TextureCache: GL textures for the DrawList's ImageSources, kept between frames by key and
// uploaded again only when the revision (or size) changes. Still images are premultiplied on
// upload and mipmapped; video frames keep their I420 planes, converted to RGB in the shader.
// Entries not used for a while are evicted.

#include <cstdint>
#include <string>
#include <unordered_map>

#include "lesson/draw/draw_list.h"
#include "render/gl/gl_objects.h"

namespace lapar {

struct GpuImage {
  enum class Kind { kPremultipliedRgba, kI420, kRgb };
  Kind kind = Kind::kPremultipliedRgba;
  gl::Texture planes[3];  // RGBA or RGB in [0]; Y, U, V for I420
  YuvMatrix matrix = YuvMatrix::kBt709;
  YuvRange range = YuvRange::kLimited;
  int width = 0;
  int height = 0;
  int64_t revision = -1;
  bool mipmapped = false;
  int64_t last_used = 0;
};

class TextureCache {
 public:
  // The textures for `source`, uploaded if new or changed. `mipmaps`: build a mip chain (asked
  // for when the picture is drawn smaller than it is). Throws lapar::Error for an empty source.
  const GpuImage& get(const ImageSource& source, bool mipmaps);
  // Call once per frame: evicts entries unused for `max_idle_frames` frames.
  void endFrame(int max_idle_frames = 120);
  size_t size() const { return entries_.size(); }
  int64_t uploads() const { return uploads_; }

 private:
  void upload(const ImageSource& source, bool mipmaps, GpuImage& image);
  std::unordered_map<std::string, GpuImage> entries_;
  int64_t frame_ = 0;
  int64_t uploads_ = 0;
};

}  // namespace lapar
