// The headless EGL back end: versions, platforms, several contexts, threads, errors.

#include <epoxy/gl.h>

#include <cstdlib>
#include <thread>

#include "media/error.h"
#include "render/gl/gl_check.h"
#include "render/gl/gl_objects.h"
#include "tests/render/gl_test.h"

namespace lapar {
namespace {

// Clears a small FBO to `value` and reads one pixel back: proves the current context renders.
uint8_t clearAndReadRed(uint8_t value) {
  gl::Texture color = gl::Texture::create2D(GL_RGBA8, 4, 4);
  gl::Framebuffer fbo = gl::Framebuffer::createWithColor(color);
  glViewport(0, 0, 4, 4);
  glClearColor(value / 255.0f, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  uint8_t pixel[4] = {};
  glReadPixels(1, 1, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, pixel);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  gl::checkGl("clearAndReadRed");
  return pixel[0];
}

using EglContextTest = test::GlTest;

TEST_F(EglContextTest, IsCoreProfileAtLeast33OnLlvmpipe) {
  GlContext& context = test::sharedGlContext();
  const GlVersion v = context.version();
  EXPECT_GE(v.major * 10 + v.minor, 33);
  GLint profile = 0;
  glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &profile);
  EXPECT_TRUE(profile & GL_CONTEXT_CORE_PROFILE_BIT);
  const std::string description = context.description();
  EXPECT_NE(description.find("llvmpipe"), std::string::npos) << description;
  EXPECT_NE(description.find("EGL"), std::string::npos) << description;
  std::printf("context: %s\n", description.c_str());
}

TEST_F(EglContextTest, AsksFor45First) {
  // llvmpipe in Mesa 22 supports 4.5 core; the ladder must not stop lower.
  const GlVersion v = test::sharedGlContext().version();
  EXPECT_GE(v.major * 10 + v.minor, 45);
}

TEST_F(EglContextTest, CreateDestroyRecreate) {
  for (int i = 0; i < 3; ++i) {
    auto context = createHeadlessContext();
    EXPECT_EQ(clearAndReadRed(static_cast<uint8_t>(100 + i)), 100 + i);
  }
  test::sharedGlContext().makeCurrent();
  EXPECT_EQ(clearAndReadRed(42), 42) << "the shared context broke when another was destroyed";
}

TEST_F(EglContextTest, ContextsOnOneDisplaySurviveEachOther) {
  auto first = createHeadlessContext();
  auto second = createHeadlessContext();
  EXPECT_EQ(first->description(), second->description());
  first.reset();  // must not eglTerminate the display `second` is on
  second->makeCurrent();
  EXPECT_EQ(clearAndReadRed(7), 7);
  second.reset();
  test::sharedGlContext().makeCurrent();
  EXPECT_EQ(clearAndReadRed(9), 9);
}

TEST_F(EglContextTest, MakeCurrentOnAnotherThread) {
  auto context = createHeadlessContext();
  context->doneCurrent();
  int red = -1;
  std::string error;
  std::thread worker([&] {
    try {
      context->makeCurrent();
      red = clearAndReadRed(200);
      context->doneCurrent();
    } catch (const Error& e) {
      error = e.what();
    }
  });
  worker.join();
  EXPECT_EQ(error, "");
  EXPECT_EQ(red, 200);
  context->makeCurrent();  // and back on this thread
  EXPECT_EQ(clearAndReadRed(201), 201);
}

// Sets LAPAR_EGL_PLATFORM for one scope.
class ScopedPlatform {
 public:
  explicit ScopedPlatform(const char* value) { setenv("LAPAR_EGL_PLATFORM", value, 1); }
  ~ScopedPlatform() { unsetenv("LAPAR_EGL_PLATFORM"); }
};

TEST_F(EglContextTest, SurfacelessPlatformWorksToo) {
  ScopedPlatform only("surfaceless");
  auto context = createHeadlessContext();
  EXPECT_NE(context->description().find("EGL surfaceless"), std::string::npos)
      << context->description();
  EXPECT_EQ(clearAndReadRed(77), 77);
}

TEST_F(EglContextTest, DevicePlatformWinsOnMesa) {
  ScopedPlatform only("device");
  auto context = createHeadlessContext();
  EXPECT_NE(context->description().find("EGL device"), std::string::npos) << context->description();
  EXPECT_EQ(clearAndReadRed(78), 78);
}

TEST_F(EglContextTest, BadPlatformOverrideIsAUsageError) {
  ScopedPlatform only("wayland");
  EXPECT_THROW(createHeadlessContext(), UsageError);
}

TEST_F(EglContextTest, NoVersionInRangeListsEveryAttempt) {
  GlContextOptions options;
  options.want = {9, 9};
  options.minimum = {9, 0};
  try {
    createHeadlessContext(options);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("createHeadlessContext: no EGL platform"), std::string::npos) << message;
    EXPECT_NE(message.find("EGL surfaceless"), std::string::npos) << message;
    EXPECT_NE(message.find("9.9 down to 9.0"), std::string::npos) << message;
  }
}

TEST_F(EglContextTest, ExplicitMinimumVersionIsHonoured) {
  GlContextOptions options;
  options.want = {3, 3};
  options.minimum = {3, 3};
  auto context = createHeadlessContext(options);
  const GlVersion v = context->version();
  // Mesa may hand out a newer compatible version; never an older one.
  EXPECT_GE(v.major * 10 + v.minor, 33);
  EXPECT_EQ(clearAndReadRed(5), 5);
}

TEST_F(EglContextTest, DebugOutputReachesStderr) {
  GlContextOptions options;
  options.debug = true;
  auto context = createHeadlessContext(options);
  ::testing::internal::CaptureStderr();
  glEnable(0xDEAD);  // GL_INVALID_ENUM, reported through GL_KHR_debug
  const std::string printed = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_INVALID_ENUM));
  EXPECT_NE(printed.find("[GL "), std::string::npos) << printed;
}

}  // namespace
}  // namespace lapar
