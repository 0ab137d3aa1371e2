// RAII GL objects: move-only shape, no double delete, texture upload with strides, FBO checks,
// GL error checks and the workaround registry.

#include "render/gl/gl_objects.h"

#include <type_traits>
#include <vector>

#include "media/error.h"
#include "render/gl/gl_check.h"
#include "tests/render/gl_test.h"

namespace lapar {
namespace {

template <class T>
constexpr bool kMoveOnly =
    !std::is_copy_constructible_v<T> && !std::is_copy_assignable_v<T> &&
    std::is_nothrow_move_constructible_v<T> && std::is_nothrow_move_assignable_v<T> &&
    std::is_nothrow_default_constructible_v<T>;
static_assert(kMoveOnly<gl::Texture>);
static_assert(kMoveOnly<gl::Buffer>);
static_assert(kMoveOnly<gl::Framebuffer>);
static_assert(kMoveOnly<gl::Renderbuffer>);
static_assert(kMoveOnly<gl::Program>);
static_assert(kMoveOnly<gl::Shader>);
static_assert(kMoveOnly<gl::VertexArray>);
static_assert(kMoveOnly<gl::Query>);
static_assert(kMoveOnly<gl::Sync>);

TEST(GlObjectsNoContext, EmptyObjectsTouchNoGl) {
  // With no context current, constructing, moving and destroying empty objects must work.
  // (Mesa ignores GL calls without a context, so this is a smoke test; the shape of
  // Object<T>::reset() is what guarantees no GL call for id 0.)
  test::sharedGlContext().doneCurrent();
  gl::Texture texture;
  gl::Buffer buffer;
  gl::Framebuffer framebuffer;
  gl::Sync sync;
  gl::Texture moved = std::move(texture);
  EXPECT_FALSE(moved);
  EXPECT_FALSE(buffer);
  EXPECT_FALSE(framebuffer);
  EXPECT_FALSE(sync);
  EXPECT_EQ(moved.id(), 0u);
  test::sharedGlContext().makeCurrent();
}

using GlObjectsTest = test::GlTest;

TEST_F(GlObjectsTest, MoveLeavesSourceEmptyAndDeletesOnce) {
  gl::Texture a = gl::Texture::create2D(GL_RGBA8, 8, 4);
  const GLuint id = a.id();
  ASSERT_NE(id, 0u);
  EXPECT_TRUE(glIsTexture(id));
  gl::Texture b = std::move(a);
  EXPECT_FALSE(a);
  EXPECT_EQ(a.id(), 0u);
  EXPECT_EQ(a.width(), 0);
  EXPECT_EQ(b.id(), id);
  EXPECT_EQ(b.width(), 8);
  EXPECT_EQ(b.height(), 4);
  EXPECT_TRUE(glIsTexture(id));
  gl::Texture c = gl::Texture::create2D(GL_R8, 2, 2);
  const GLuint c_id = c.id();
  c = std::move(b);  // deletes c's old texture, keeps b's
  EXPECT_FALSE(glIsTexture(c_id));
  EXPECT_TRUE(glIsTexture(id));
  c = gl::Texture();
  EXPECT_FALSE(glIsTexture(id));
}

TEST_F(GlObjectsTest, ReleaseAndWrapHandOwnershipOver) {
  GLuint id = 0;
  {
    gl::Buffer buffer = gl::Buffer::create();
    buffer.setData(GL_ARRAY_BUFFER, 16, nullptr, GL_STATIC_DRAW);
    id = buffer.release();
    EXPECT_FALSE(buffer);
  }
  EXPECT_TRUE(glIsBuffer(id)) << "release() must not delete";
  { gl::Buffer wrapped = gl::Buffer::wrap(id); }
  EXPECT_FALSE(glIsBuffer(id)) << "a wrapped buffer is owned and deleted";
}

TEST_F(GlObjectsTest, EveryTypeCreatesAndDeletes) {
  GLuint ids[6];
  {
    auto fbo = gl::Framebuffer::create();
    fbo.bind();
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    auto rbo = gl::Renderbuffer::create(GL_DEPTH24_STENCIL8, 16, 16);
    auto program = gl::Program::create();
    auto shader = gl::Shader::create(GL_VERTEX_SHADER);
    auto vao = gl::VertexArray::create();
    vao.bind();
    glBindVertexArray(0);
    auto query = gl::Query::create();
    glBeginQuery(GL_SAMPLES_PASSED, query.id());
    glEndQuery(GL_SAMPLES_PASSED);
    ids[0] = fbo.id(), ids[1] = rbo.id(), ids[2] = program.id(), ids[3] = shader.id(),
    ids[4] = vao.id(), ids[5] = query.id();
    EXPECT_TRUE(glIsFramebuffer(ids[0]));
    EXPECT_TRUE(glIsRenderbuffer(ids[1]));
    EXPECT_TRUE(glIsProgram(ids[2]));
    EXPECT_TRUE(glIsShader(ids[3]));
    EXPECT_TRUE(glIsVertexArray(ids[4]));
    EXPECT_TRUE(glIsQuery(ids[5]));
  }
  EXPECT_FALSE(glIsFramebuffer(ids[0]));
  EXPECT_FALSE(glIsRenderbuffer(ids[1]));
  EXPECT_FALSE(glIsProgram(ids[2]));
  EXPECT_FALSE(glIsShader(ids[3]));
  EXPECT_FALSE(glIsVertexArray(ids[4]));
  EXPECT_FALSE(glIsQuery(ids[5]));
}

std::vector<uint8_t> readR8(const gl::Texture& texture) {
  std::vector<uint8_t> out(static_cast<size_t>(texture.width()) * texture.height());
  texture.bind(0);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glGetTexImage(GL_TEXTURE_2D, 0, GL_RED, GL_UNSIGNED_BYTE, out.data());
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  return out;
}

TEST_F(GlObjectsTest, UploadsOddWidthR8PlaneWithStride) {
  // A 7x5 plane inside a 9-byte-stride buffer (like a cropped decoder plane).
  constexpr int kW = 7, kH = 5, kStride = 9;
  std::vector<uint8_t> plane(kStride * kH, 0xEE);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) plane[y * kStride + x] = static_cast<uint8_t>(y * 16 + x);
  gl::Texture texture = gl::Texture::create2D(GL_R8, kW, kH);
  texture.upload(GL_RED, GL_UNSIGNED_BYTE, plane.data(), kStride);
  const auto read = readR8(texture);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) ASSERT_EQ(read[y * kW + x], y * 16 + x) << x << "," << y;
  GLint alignment = 0;
  glGetIntegerv(GL_UNPACK_ALIGNMENT, &alignment);
  EXPECT_EQ(alignment, 4) << "upload must restore the pixel-store state";
}

TEST_F(GlObjectsTest, UploadsTightOddWidthAndSubRectangle) {
  constexpr int kW = 5, kH = 3;
  std::vector<uint8_t> tight(kW * kH);
  for (int i = 0; i < kW * kH; ++i) tight[i] = static_cast<uint8_t>(i + 1);
  gl::Texture texture = gl::Texture::create2D(GL_R8, kW, kH);
  texture.upload(GL_RED, GL_UNSIGNED_BYTE, tight.data());
  const uint8_t patch[] = {200, 201, 202, 203};  // 2x2 at (3, 1)
  texture.upload(3, 1, 2, 2, GL_RED, GL_UNSIGNED_BYTE, patch, 2);
  const auto read = readR8(texture);
  EXPECT_EQ(read[0], 1);
  EXPECT_EQ(read[1 * kW + 2], 8);
  EXPECT_EQ(read[1 * kW + 3], 200);
  EXPECT_EQ(read[1 * kW + 4], 201);
  EXPECT_EQ(read[2 * kW + 3], 202);
  EXPECT_EQ(read[2 * kW + 4], 203);
}

TEST_F(GlObjectsTest, UploadOutsideTheTextureThrows) {
  gl::Texture texture = gl::Texture::create2D(GL_R8, 4, 4);
  uint8_t data[16] = {};
  EXPECT_THROW(texture.upload(2, 2, 4, 4, GL_RED, GL_UNSIGNED_BYTE, data), Error);
}

TEST_F(GlObjectsTest, BadTextureSizeNamesIt) {
  try {
    gl::Texture::create2D(GL_RGBA8, 0, 10);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad size 0x10"), std::string::npos) << e.what();
  }
}

TEST_F(GlObjectsTest, IncompleteFramebufferNamesTheStatus) {
  gl::Framebuffer fbo = gl::Framebuffer::create();
  try {
    fbo.checkComplete("under test");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "framebuffer under test is incomplete: "
                 "GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT");
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

TEST_F(GlObjectsTest, FramebufferWithColorAndDepthIsComplete) {
  gl::Texture color = gl::Texture::create2D(GL_RGBA8, 33, 17);
  gl::Framebuffer fbo = gl::Framebuffer::createWithColor(color);
  gl::Renderbuffer depth = gl::Renderbuffer::create(GL_DEPTH24_STENCIL8, 33, 17);
  fbo.attachDepth(depth);
  EXPECT_NO_THROW(fbo.checkComplete("colour + depth"));
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

TEST_F(GlObjectsTest, FenceSignals) {
  gl::Sync fence = gl::Sync::fence();
  ASSERT_TRUE(fence);
  EXPECT_TRUE(fence.wait(1'000'000'000));
  EXPECT_TRUE(fence.signaled());
  gl::Sync moved = std::move(fence);
  EXPECT_FALSE(fence);
  EXPECT_TRUE(moved);
}

TEST_F(GlObjectsTest, CheckGlNamesTheErrorAndWhere) {
  glEnable(0xDEAD);
  try {
    gl::checkGl("enabling nonsense");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "GL error after enabling nonsense: GL_INVALID_ENUM (0x0500)");
  }
  EXPECT_NO_THROW(gl::checkGl("nothing"));
}

TEST(GlWorkarounds, KnownOnesAreListedAndSwitchable) {
  ASSERT_TRUE(gl::workaroundEnabled("mesa-keep-driver-loaded"));
  gl::setWorkaroundEnabled("mesa-keep-driver-loaded", false);
  EXPECT_FALSE(gl::workaroundEnabled("mesa-keep-driver-loaded"));
  gl::setWorkaroundEnabled("mesa-keep-driver-loaded", true);
  bool listed = false;
  for (const gl::Workaround& w : gl::workarounds())
    listed |= std::string(w.name) == "mesa-keep-driver-loaded";
  EXPECT_TRUE(listed);
}

TEST(GlWorkarounds, UnknownNameThrowsListingKnownOnes) {
  try {
    gl::workaroundEnabled("no-such-workaround");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown GL workaround 'no-such-workaround' (known: "
                                         "mesa-keep-driver-loaded"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace lapar
