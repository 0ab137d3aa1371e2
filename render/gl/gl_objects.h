#pragma once
// Move-only RAII owners for GL objects (Magnum/OBS style), namespace lapar::gl.
//
// Every type follows one shape:
//   T t;                      empty ("NoCreate"): touches no GL, fine before a context exists
//   T::create(...)            creates the object (needs a current context)
//   t.id(), bool(t)           the GL name; whether there is one
//   t.release()               gives the name up without deleting it
//   T::wrap(id)               takes ownership of a name made elsewhere
// Moving leaves the source empty; assigning over an object deletes the old one. The destructor
// deletes with the context that is current then: destroy GL objects before their context.
//
// Only what the compositor needs: these are owners with a few helpers, not a GL abstraction.
// Helpers that need a binding bind the object (to the active texture unit, GL_FRAMEBUFFER,
// ...) and leave it bound.

#include <epoxy/gl.h>

#include <cstddef>
#include <cstdint>
#include <utility>

namespace lapar::gl {

// The shared part: owns one GLuint, deleted by Derived::destroy(GLuint).
template <class Derived>
class Object {
 public:
  Object() = default;
  Object(const Object&) = delete;
  Object& operator=(const Object&) = delete;
  Object(Object&& other) noexcept : id_(std::exchange(other.id_, 0)) {}
  Object& operator=(Object&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = std::exchange(other.id_, 0);
    }
    return *this;
  }
  ~Object() { reset(); }

  GLuint id() const { return id_; }
  explicit operator bool() const { return id_ != 0; }
  GLuint release() { return std::exchange(id_, 0); }
  static Derived wrap(GLuint id) {
    Derived object;
    object.id_ = id;
    return object;
  }

 protected:
  void reset() {
    if (id_ != 0) Derived::destroy(id_);
    id_ = 0;
  }
  GLuint id_ = 0;
};

// A 2D texture. create2D gives immutable storage (glTexStorage2D) when the context has it,
// linear filtering and clamp-to-edge, so it is complete and sampleable at once.
class Texture : public Object<Texture> {
 public:
  Texture() = default;
  Texture(Texture&& other) noexcept;
  Texture& operator=(Texture&& other) noexcept;

  // Throws lapar::Error for sizes <= 0 or above GL_MAX_TEXTURE_SIZE, or an internal format this
  // helper does not know (R8, RG8, RGB8, RGBA8, SRGB8_ALPHA8, R16, R16F, RG16F, RGBA16F, R32F,
  // RGBA32F, DEPTH24_STENCIL8, DEPTH_COMPONENT24, DEPTH_COMPONENT32F).
  static Texture create2D(GLenum internal_format, int width, int height, int levels = 1);
  // Takes ownership of a texture made elsewhere; the size is what the caller says.
  static Texture wrap(GLuint id, int width = 0, int height = 0, GLenum internal_format = 0);

  // Uploads a width x height rectangle at (x, y) of level 0 from `pixels`, whose rows are
  // `row_stride_bytes` apart (0 = tightly packed). `format`/`type` describe the client data
  // (e.g. GL_RED/GL_UNSIGNED_BYTE for an 8-bit plane). Any stride that is a whole number of
  // pixels works, odd widths included; pixel-store state is restored afterwards. With a
  // GL_PIXEL_UNPACK_BUFFER bound, `pixels` is an offset into it.
  void upload(int x, int y, int width, int height, GLenum format, GLenum type, const void* pixels,
              size_t row_stride_bytes = 0);
  // The whole level 0.
  void upload(GLenum format, GLenum type, const void* pixels, size_t row_stride_bytes = 0) {
    upload(0, 0, width_, height_, format, type, pixels, row_stride_bytes);
  }

  void bind(int unit) const;  // glActiveTexture(GL_TEXTURE0 + unit) + glBindTexture
  void setFilter(GLenum min_filter, GLenum mag_filter);
  void setWrap(GLenum wrap_s, GLenum wrap_t);
  void generateMipmap();

  int width() const { return width_; }
  int height() const { return height_; }
  GLenum internalFormat() const { return internal_format_; }

  static void destroy(GLuint id) { glDeleteTextures(1, &id); }

 private:
  int width_ = 0;
  int height_ = 0;
  GLenum internal_format_ = 0;
};

// A buffer object (vertices, indices, uniforms, pixel pack/unpack).
class Buffer : public Object<Buffer> {
 public:
  static Buffer create();
  // glBufferData on `target` (binds it there). Records the size.
  void setData(GLenum target, size_t bytes, const void* data, GLenum usage);
  void setSubData(GLenum target, size_t offset, size_t bytes, const void* data);
  void bind(GLenum target) const { glBindBuffer(target, id_); }
  size_t size() const { return size_; }

  static void destroy(GLuint id) { glDeleteBuffers(1, &id); }

 private:
  size_t size_ = 0;
};

// A renderbuffer (depth/stencil, or a multisampled colour target).
class Renderbuffer : public Object<Renderbuffer> {
 public:
  // samples = 0: single-sampled. Throws lapar::Error when GL rejects the storage.
  static Renderbuffer create(GLenum internal_format, int width, int height, int samples = 0);
  int width() const { return width_; }
  int height() const { return height_; }

  static void destroy(GLuint id) { glDeleteRenderbuffers(1, &id); }

 private:
  int width_ = 0;
  int height_ = 0;
};

// A framebuffer object. The attachments are not owned: keep them alive while it is used.
class Framebuffer : public Object<Framebuffer> {
 public:
  static Framebuffer create();
  // A complete FBO with `color` on GL_COLOR_ATTACHMENT0 (throws like checkComplete).
  static Framebuffer createWithColor(const Texture& color);

  void attachColor(const Texture& texture, int index = 0);
  void attachColor(const Renderbuffer& renderbuffer, int index = 0);
  // GL_DEPTH_STENCIL_ATTACHMENT, or GL_DEPTH_ATTACHMENT for a depth-only format.
  void attachDepth(const Renderbuffer& renderbuffer, bool has_stencil = true);
  // Throws lapar::Error "framebuffer <where> is incomplete: GL_FRAMEBUFFER_INCOMPLETE_...".
  void checkComplete(const char* where) const;
  void bind(GLenum target = GL_FRAMEBUFFER) const { glBindFramebuffer(target, id_); }

  static void destroy(GLuint id) { glDeleteFramebuffers(1, &id); }
};

// A shader stage object; see shader_library.h for compiling from shaders/*.glsl.
class Shader : public Object<Shader> {
 public:
  static Shader create(GLenum stage);  // GL_VERTEX_SHADER, GL_FRAGMENT_SHADER, ...
  static void destroy(GLuint id) { glDeleteShader(id); }
};

// A linked program; see shader_library.h for building one.
class Program : public Object<Program> {
 public:
  static Program create();
  void use() const { glUseProgram(id_); }
  GLint uniform(const char* name) const { return glGetUniformLocation(id_, name); }
  static void destroy(GLuint id) { glDeleteProgram(id); }
};

// A vertex array object (core profile draws need one bound, even without attributes).
class VertexArray : public Object<VertexArray> {
 public:
  static VertexArray create();
  void bind() const { glBindVertexArray(id_); }
  static void destroy(GLuint id) { glDeleteVertexArrays(1, &id); }
};

// A query object (GL_TIME_ELAPSED, GL_SAMPLES_PASSED, ...).
class Query : public Object<Query> {
 public:
  static Query create();
  static void destroy(GLuint id) { glDeleteQueries(1, &id); }
};

// A fence (glFenceSync). Same shape as the others, but the handle is a GLsync.
class Sync {
 public:
  Sync() = default;
  Sync(const Sync&) = delete;
  Sync& operator=(const Sync&) = delete;
  Sync(Sync&& other) noexcept : sync_(std::exchange(other.sync_, nullptr)) {}
  Sync& operator=(Sync&& other) noexcept;
  ~Sync() { reset(); }

  // Inserts a fence after the commands issued so far.
  static Sync fence();
  static Sync wrap(GLsync sync);

  // Flushes and waits up to timeout_ns; true when the fence has signalled. Throws lapar::Error
  // on GL_WAIT_FAILED.
  bool wait(uint64_t timeout_ns);
  bool signaled() const;

  GLsync id() const { return sync_; }
  explicit operator bool() const { return sync_ != nullptr; }
  GLsync release() { return std::exchange(sync_, nullptr); }

 private:
  void reset();
  GLsync sync_ = nullptr;
};

}  // namespace lapar::gl
