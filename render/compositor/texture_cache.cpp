#include "render/compositor/texture_cache.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "media/error.h"

namespace lapar {
namespace {

int mipLevels(int width, int height) {
  return 1 + static_cast<int>(std::floor(std::log2(std::max(width, height))));
}

std::string cacheKey(const ImageSource& source) {
  if (!source.key.empty()) return source.key;
  char buffer[48];
  const void* data = source.rgba.empty() ? static_cast<const void*>(source.frame.yuv.y.data)
                                         : static_cast<const void*>(source.rgba.data);
  std::snprintf(buffer, sizeof(buffer), "anonymous:%p", data);
  return buffer;
}

cv::Mat premultiplied(const cv::Mat& rgba) {
  cv::Mat out(rgba.size(), CV_8UC4);
  for (int y = 0; y < rgba.rows; ++y) {
    const cv::Vec4b* in = rgba.ptr<cv::Vec4b>(y);
    cv::Vec4b* o = out.ptr<cv::Vec4b>(y);
    for (int x = 0; x < rgba.cols; ++x) {
      const int a = in[x][3];
      o[x] = cv::Vec4b((in[x][0] * a + 127) / 255, (in[x][1] * a + 127) / 255,
                       (in[x][2] * a + 127) / 255, a);
    }
  }
  return out;
}

gl::Texture makeTexture(GLenum format, int width, int height, bool mipmaps) {
  gl::Texture texture =
      gl::Texture::create2D(format, width, height, mipmaps ? mipLevels(width, height) : 1);
  texture.setWrap(GL_CLAMP_TO_EDGE, GL_CLAMP_TO_EDGE);
  texture.setFilter(mipmaps ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR, GL_LINEAR);
  if (mipmaps && epoxy_has_gl_extension("GL_EXT_texture_filter_anisotropic"))
    glTexParameterf(GL_TEXTURE_2D, GL_TEXTURE_MAX_ANISOTROPY_EXT, 8.0f);
  return texture;
}

void uploadPlane(gl::Texture& texture, const cv::Mat& plane, GLenum format, bool mipmaps) {
  texture.upload(format, GL_UNSIGNED_BYTE, plane.data, plane.step[0]);
  if (mipmaps) texture.generateMipmap();
}

}  // namespace

const GpuImage& TextureCache::get(const ImageSource& source, bool mipmaps) {
  if (source.rgba.empty() && source.frame.empty())
    throw Error("TextureCache: image '" + source.key + "' has no pixels");
  GpuImage& image = entries_[cacheKey(source)];
  image.last_used = frame_;
  const bool stale = image.revision != source.revision || image.width != source.width() ||
                     image.height != source.height() || (mipmaps && !image.mipmapped);
  if (stale) upload(source, mipmaps || image.mipmapped, image);
  return image;
}

void TextureCache::upload(const ImageSource& source, bool mipmaps, GpuImage& image) {
  const int w = source.width(), h = source.height();
  const bool reshape = image.width != w || image.height != h || image.mipmapped != mipmaps;
  ++uploads_;
  if (!source.rgba.empty()) {
    if (source.rgba.type() != CV_8UC4)
      throw Error("TextureCache: image '" + source.key + "' must be 8-bit RGBA");
    if (reshape || image.kind != GpuImage::Kind::kPremultipliedRgba)
      image.planes[0] = makeTexture(GL_RGBA8, w, h, mipmaps);
    image.kind = GpuImage::Kind::kPremultipliedRgba;
    image.planes[0].bind(0);
    uploadPlane(image.planes[0], premultiplied(source.rgba), GL_RGBA, mipmaps);
  } else if (!source.frame.yuv.empty()) {
    const YuvPlanes& yuv = source.frame.yuv;
    if (reshape || image.kind != GpuImage::Kind::kI420) {
      image.planes[0] = makeTexture(GL_R8, yuv.y.cols, yuv.y.rows, mipmaps);
      image.planes[1] = makeTexture(GL_R8, yuv.u.cols, yuv.u.rows, mipmaps);
      image.planes[2] = makeTexture(GL_R8, yuv.v.cols, yuv.v.rows, mipmaps);
    }
    image.kind = GpuImage::Kind::kI420;
    image.matrix = yuv.matrix;
    image.range = yuv.range;
    const cv::Mat* planes[3] = {&yuv.y, &yuv.u, &yuv.v};
    for (int i = 0; i < 3; ++i) {
      image.planes[i].bind(0);
      uploadPlane(image.planes[i], *planes[i], GL_RED, mipmaps);
    }
  } else {
    const cv::Mat& pixels = source.frame.image;
    const bool bgr = pixels.type() == CV_8UC3;
    if (!bgr && pixels.type() != CV_8UC4)
      throw Error("TextureCache: frame '" + source.key + "' must be BGR8 or RGBA8");
    if (reshape || image.kind != GpuImage::Kind::kRgb)
      image.planes[0] = makeTexture(bgr ? GL_RGB8 : GL_RGBA8, w, h, mipmaps);
    image.kind = GpuImage::Kind::kRgb;
    image.planes[0].bind(0);
    uploadPlane(image.planes[0], pixels, bgr ? GL_BGR : GL_RGBA, mipmaps);
  }
  image.width = w;
  image.height = h;
  image.revision = source.revision;
  image.mipmapped = mipmaps;
}

void TextureCache::endFrame(int max_idle_frames) {
  ++frame_;
  std::erase_if(entries_, [&](const auto& entry) {
    return frame_ - entry.second.last_used > max_idle_frames;
  });
}

}  // namespace lapar
