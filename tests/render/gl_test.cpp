#include "tests/render/gl_test.h"

#include <epoxy/gl.h>

#include <memory>

#include "media/error.h"
#include "render/gl/gl_check.h"

namespace lapar::test {
namespace {

std::unique_ptr<GlContext>& contextSlot() {
  static std::unique_ptr<GlContext> context;
  return context;
}

// Destroys the shared context while Mesa is still fully alive (not from a static destructor).
class SharedContextEnvironment : public ::testing::Environment {
 public:
  void TearDown() override {
    if (contextSlot()) contextSlot()->makeCurrent();
    contextSlot().reset();
  }
};

[[maybe_unused]] auto* const kEnvironment =
    ::testing::AddGlobalTestEnvironment(new SharedContextEnvironment);

}  // namespace

GlContext& sharedGlContext() {
  if (!contextSlot()) contextSlot() = createHeadlessContext();
  return *contextSlot();
}

void GlTest::SetUp() {
  sharedGlContext().makeCurrent();
  ASSERT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR)) << "a GL error leaked into this test";
}

void GlTest::TearDown() {
  sharedGlContext().makeCurrent();  // a test may have switched contexts
  try {
    gl::checkGl(::testing::UnitTest::GetInstance()->current_test_info()->name());
  } catch (const Error& e) {
    ADD_FAILURE() << e.what();
  }
}

}  // namespace lapar::test
