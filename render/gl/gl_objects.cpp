#include "render/gl/gl_objects.h"

#include <algorithm>
#include <cstdio>
#include <string>

#include "media/error.h"
#include "media/message_text.h"
#include "render/gl/gl_check.h"

namespace lapar::gl {
namespace {

struct FormatInfo {
  GLenum internal_format;
  GLenum format;  // client format/type for the glTexImage2D fallback
  GLenum type;
};

constexpr FormatInfo kFormats[] = {
    {GL_R8, GL_RED, GL_UNSIGNED_BYTE},
    {GL_RG8, GL_RG, GL_UNSIGNED_BYTE},
    {GL_RGB8, GL_RGB, GL_UNSIGNED_BYTE},
    {GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE},
    {GL_SRGB8_ALPHA8, GL_RGBA, GL_UNSIGNED_BYTE},
    {GL_R16, GL_RED, GL_UNSIGNED_SHORT},
    {GL_R16F, GL_RED, GL_HALF_FLOAT},
    {GL_RG16F, GL_RG, GL_HALF_FLOAT},
    {GL_RGBA16F, GL_RGBA, GL_HALF_FLOAT},
    {GL_R32F, GL_RED, GL_FLOAT},
    {GL_RGBA32F, GL_RGBA, GL_FLOAT},
    {GL_DEPTH24_STENCIL8, GL_DEPTH_STENCIL, GL_UNSIGNED_INT_24_8},
    {GL_DEPTH_COMPONENT24, GL_DEPTH_COMPONENT, GL_UNSIGNED_INT},
    {GL_DEPTH_COMPONENT32F, GL_DEPTH_COMPONENT, GL_FLOAT},
};

const FormatInfo& formatInfo(GLenum internal_format) {
  for (const auto& f : kFormats)
    if (f.internal_format == internal_format) return f;
  throw Error("Texture::create2D: unsupported internal format 0x" + [&] {
    char hex[16];
    std::snprintf(hex, sizeof(hex), "%04X", internal_format);
    return std::string(hex);
  }());
}

int components(GLenum format) {
  static constexpr std::pair<GLenum, int> kComponents[] = {
      {GL_RED, 1},  {GL_RED_INTEGER, 1}, {GL_DEPTH_COMPONENT, 1},
      {GL_RG, 2},   {GL_RG_INTEGER, 2},  {GL_DEPTH_STENCIL, 2},
      {GL_RGB, 3},  {GL_BGR, 3},         {GL_RGB_INTEGER, 3},
      {GL_RGBA, 4}, {GL_BGRA, 4},        {GL_RGBA_INTEGER, 4}};
  for (const auto& [f, n] : kComponents)
    if (f == format) return n;
  return 0;
}

int bytesPerComponent(GLenum type) {
  static constexpr std::pair<GLenum, int> kBytes[] = {
      {GL_UNSIGNED_BYTE, 1}, {GL_BYTE, 1},       {GL_UNSIGNED_SHORT, 2},
      {GL_SHORT, 2},         {GL_HALF_FLOAT, 2}, {GL_UNSIGNED_INT, 4},
      {GL_INT, 4},           {GL_FLOAT, 4}};
  for (const auto& [t, n] : kBytes)
    if (t == type) return n;
  return 0;
}

const char* framebufferStatusName(GLenum status) {
#define LAPAR_FB_NAME(code) \
  std::pair<GLenum, const char*> { code, #code }
  static constexpr std::pair<GLenum, const char*> kNames[] = {
      LAPAR_FB_NAME(GL_FRAMEBUFFER_COMPLETE),
      LAPAR_FB_NAME(GL_FRAMEBUFFER_UNDEFINED),
      LAPAR_FB_NAME(GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT),
      LAPAR_FB_NAME(GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT),
      LAPAR_FB_NAME(GL_FRAMEBUFFER_INCOMPLETE_DRAW_BUFFER),
      LAPAR_FB_NAME(GL_FRAMEBUFFER_INCOMPLETE_READ_BUFFER),
      LAPAR_FB_NAME(GL_FRAMEBUFFER_UNSUPPORTED),
      LAPAR_FB_NAME(GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE),
      LAPAR_FB_NAME(GL_FRAMEBUFFER_INCOMPLETE_LAYER_TARGETS),
  };
#undef LAPAR_FB_NAME
  for (const auto& [code, name] : kNames)
    if (code == status) return name;
  return "unknown framebuffer status";
}

}  // namespace

// ---- Texture ----

Texture::Texture(Texture&& other) noexcept
    : Object(std::move(other)),
      width_(std::exchange(other.width_, 0)),
      height_(std::exchange(other.height_, 0)),
      internal_format_(std::exchange(other.internal_format_, 0)) {}

Texture& Texture::operator=(Texture&& other) noexcept {
  Object::operator=(std::move(other));
  width_ = std::exchange(other.width_, 0);
  height_ = std::exchange(other.height_, 0);
  internal_format_ = std::exchange(other.internal_format_, 0);
  return *this;
}

Texture Texture::create2D(GLenum internal_format, int width, int height, int levels) {
  const FormatInfo& info = formatInfo(internal_format);
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  if (width <= 0 || height <= 0 || width > max_size || height > max_size || levels < 1)
    throw Error("Texture::create2D: bad size " + sizeText(width, height) + " (" +
                std::to_string(levels) + " levels, GL_MAX_TEXTURE_SIZE " +
                std::to_string(max_size) + ")");
  Texture texture = wrap(0, width, height, internal_format);
  glGenTextures(1, &texture.id_);
  glBindTexture(GL_TEXTURE_2D, texture.id_);
  if (epoxy_gl_version() >= 42 || epoxy_has_gl_extension("GL_ARB_texture_storage")) {
    glTexStorage2D(GL_TEXTURE_2D, levels, internal_format, width, height);
  } else {
    for (int level = 0; level < levels; ++level) {
      glTexImage2D(GL_TEXTURE_2D, level, static_cast<GLint>(internal_format),
                   std::max(1, width >> level), std::max(1, height >> level), 0, info.format,
                   info.type, nullptr);
    }
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, levels - 1);
  }
  // The default GL_NEAREST_MIPMAP_LINEAR leaves a one-level mutable texture incomplete.
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER,
                  levels > 1 ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  checkGl("Texture::create2D");
  return texture;
}

Texture Texture::wrap(GLuint id, int width, int height, GLenum internal_format) {
  Texture texture = Object::wrap(id);
  texture.width_ = width;
  texture.height_ = height;
  texture.internal_format_ = internal_format;
  return texture;
}

void Texture::upload(int x, int y, int width, int height, GLenum format, GLenum type,
                     const void* pixels, size_t row_stride_bytes) {
  const int pixel_bytes = components(format) * bytesPerComponent(type);
  if (pixel_bytes == 0) throw Error("Texture::upload: unsupported client format/type");
  if (x < 0 || y < 0 || width < 0 || height < 0 || x + width > width_ || y + height > height_)
    throw Error("Texture::upload: rectangle " + sizeText(width, height) + " at " +
                std::to_string(x) + "," + std::to_string(y) + " is outside the " +
                sizeText(width_, height_) + " texture");
  if (row_stride_bytes == 0) row_stride_bytes = static_cast<size_t>(width) * pixel_bytes;
  if (row_stride_bytes % pixel_bytes != 0 ||
      row_stride_bytes < static_cast<size_t>(width) * pixel_bytes)
    throw Error("Texture::upload: row stride " + std::to_string(row_stride_bytes) +
                " is not a whole number of pixels >= the width");
  // Alignment 1 + row length in pixels describes any stride exactly; the default alignment of
  // 4 would skew every row of an odd-width R8 plane.
  GLint old_alignment = 4, old_row_length = 0, old_skip_pixels = 0, old_skip_rows = 0;
  glGetIntegerv(GL_UNPACK_ALIGNMENT, &old_alignment);
  glGetIntegerv(GL_UNPACK_ROW_LENGTH, &old_row_length);
  glGetIntegerv(GL_UNPACK_SKIP_PIXELS, &old_skip_pixels);
  glGetIntegerv(GL_UNPACK_SKIP_ROWS, &old_skip_rows);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glPixelStorei(GL_UNPACK_ROW_LENGTH, static_cast<GLint>(row_stride_bytes / pixel_bytes));
  glPixelStorei(GL_UNPACK_SKIP_PIXELS, 0);
  glPixelStorei(GL_UNPACK_SKIP_ROWS, 0);
  glBindTexture(GL_TEXTURE_2D, id_);
  glTexSubImage2D(GL_TEXTURE_2D, 0, x, y, width, height, format, type, pixels);
  glPixelStorei(GL_UNPACK_ALIGNMENT, old_alignment);
  glPixelStorei(GL_UNPACK_ROW_LENGTH, old_row_length);
  glPixelStorei(GL_UNPACK_SKIP_PIXELS, old_skip_pixels);
  glPixelStorei(GL_UNPACK_SKIP_ROWS, old_skip_rows);
}

void Texture::bind(int unit) const {
  glActiveTexture(GL_TEXTURE0 + unit);
  glBindTexture(GL_TEXTURE_2D, id_);
}

void Texture::setFilter(GLenum min_filter, GLenum mag_filter) {
  glBindTexture(GL_TEXTURE_2D, id_);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, static_cast<GLint>(min_filter));
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, static_cast<GLint>(mag_filter));
}

void Texture::setWrap(GLenum wrap_s, GLenum wrap_t) {
  glBindTexture(GL_TEXTURE_2D, id_);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, static_cast<GLint>(wrap_s));
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, static_cast<GLint>(wrap_t));
}

void Texture::generateMipmap() {
  glBindTexture(GL_TEXTURE_2D, id_);
  glGenerateMipmap(GL_TEXTURE_2D);
}

// ---- Buffer ----

Buffer Buffer::create() {
  Buffer buffer;
  glGenBuffers(1, &buffer.id_);
  return buffer;
}

void Buffer::setData(GLenum target, size_t bytes, const void* data, GLenum usage) {
  glBindBuffer(target, id_);
  glBufferData(target, static_cast<GLsizeiptr>(bytes), data, usage);
  size_ = bytes;
}

void Buffer::setSubData(GLenum target, size_t offset, size_t bytes, const void* data) {
  if (offset + bytes > size_)
    throw Error("Buffer::setSubData: " + std::to_string(bytes) + " bytes at " +
                std::to_string(offset) + " overrun the " + std::to_string(size_) + "-byte buffer");
  glBindBuffer(target, id_);
  glBufferSubData(target, static_cast<GLintptr>(offset), static_cast<GLsizeiptr>(bytes), data);
}

// ---- Renderbuffer ----

Renderbuffer Renderbuffer::create(GLenum internal_format, int width, int height, int samples) {
  Renderbuffer renderbuffer;
  glGenRenderbuffers(1, &renderbuffer.id_);
  glBindRenderbuffer(GL_RENDERBUFFER, renderbuffer.id_);
  if (samples > 0) {
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, internal_format, width, height);
  } else {
    glRenderbufferStorage(GL_RENDERBUFFER, internal_format, width, height);
  }
  checkGl(("Renderbuffer::create " + sizeText(width, height) + " x" + std::to_string(samples) +
           " samples")
              .c_str());
  renderbuffer.width_ = width;
  renderbuffer.height_ = height;
  return renderbuffer;
}

// ---- Framebuffer ----

Framebuffer Framebuffer::create() {
  Framebuffer framebuffer;
  glGenFramebuffers(1, &framebuffer.id_);
  return framebuffer;
}

Framebuffer Framebuffer::createWithColor(const Texture& color) {
  Framebuffer framebuffer = create();
  framebuffer.attachColor(color);
  framebuffer.checkComplete(
      ("with a " + sizeText(color.width(), color.height()) + " colour texture").c_str());
  return framebuffer;
}

void Framebuffer::attachColor(const Texture& texture, int index) {
  bind();
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + index, GL_TEXTURE_2D, texture.id(),
                         0);
}

void Framebuffer::attachColor(const Renderbuffer& renderbuffer, int index) {
  bind();
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + index, GL_RENDERBUFFER,
                            renderbuffer.id());
}

void Framebuffer::attachDepth(const Renderbuffer& renderbuffer, bool has_stencil) {
  bind();
  glFramebufferRenderbuffer(GL_FRAMEBUFFER,
                            has_stencil ? GL_DEPTH_STENCIL_ATTACHMENT : GL_DEPTH_ATTACHMENT,
                            GL_RENDERBUFFER, renderbuffer.id());
}

void Framebuffer::checkComplete(const char* where) const {
  bind();
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE)
    throw Error(std::string("framebuffer ") + where +
                " is incomplete: " + framebufferStatusName(status));
}

// ---- Shader, Program, VertexArray, Query ----

Shader Shader::create(GLenum stage) {
  const GLuint id = glCreateShader(stage);
  if (id == 0) checkGl("glCreateShader");
  return wrap(id);
}

Program Program::create() { return wrap(glCreateProgram()); }

VertexArray VertexArray::create() {
  VertexArray vao;
  glGenVertexArrays(1, &vao.id_);
  return vao;
}

Query Query::create() {
  Query query;
  glGenQueries(1, &query.id_);
  return query;
}

// ---- Sync ----

Sync& Sync::operator=(Sync&& other) noexcept {
  if (this != &other) {
    reset();
    sync_ = std::exchange(other.sync_, nullptr);
  }
  return *this;
}

void Sync::reset() {
  if (sync_ != nullptr) glDeleteSync(sync_);
  sync_ = nullptr;
}

Sync Sync::fence() { return wrap(glFenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0)); }

Sync Sync::wrap(GLsync sync) {
  Sync out;
  out.sync_ = sync;
  return out;
}

bool Sync::wait(uint64_t timeout_ns) {
  const GLenum result = glClientWaitSync(sync_, GL_SYNC_FLUSH_COMMANDS_BIT, timeout_ns);
  if (result == GL_WAIT_FAILED) {
    checkGl("glClientWaitSync");
    throw Error("glClientWaitSync returned GL_WAIT_FAILED");
  }
  return result == GL_ALREADY_SIGNALED || result == GL_CONDITION_SATISFIED;
}

bool Sync::signaled() const {
  GLint value = GL_UNSIGNALED;
  glGetSynciv(sync_, GL_SYNC_STATUS, 1, nullptr, &value);
  return value == GL_SIGNALED;
}

}  // namespace lapar::gl
