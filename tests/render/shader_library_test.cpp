// The shader library: embedded lookup, #version injection, line numbers in errors, and a real
// draw into an FBO read back with glReadPixels.

#include "render/gl/shader_library.h"

#include <vector>

#include "media/error.h"
#include "render/gl/gl_check.h"
#include "tests/render/gl_test.h"

namespace lapar {
namespace {

TEST(ShaderLibrary, FindsEmbeddedFiles) {
  EXPECT_NE(shaderSource("test_solid.vert.glsl").find("gl_VertexID"), std::string_view::npos);
  EXPECT_NE(shaderSource("test_solid.frag.glsl").find("u_color"), std::string_view::npos);
}

TEST(ShaderLibrary, MissingFileListsKnownNames) {
  try {
    shaderSource("nope.frag.glsl");
    FAIL();
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("shader 'nope.frag.glsl' is not in the shader library"),
              std::string::npos)
        << message;
    EXPECT_NE(message.find("test_solid.frag.glsl"), std::string::npos) << message;
  }
}

using ShaderLibraryTest = test::GlTest;

// Mesa writes "0:3(22): error: ..."; other drivers "0(3) : error ...".
bool mentionsLine(const std::string& log, int line) {
  const std::string n = std::to_string(line);
  return log.find("0:" + n + "(") != std::string::npos ||
         log.find("0(" + n + ")") != std::string::npos;
}

TEST_F(ShaderLibraryTest, VersionLineMatchesContext) {
  // llvmpipe gives 4.5 core.
  EXPECT_EQ(glslVersionLine(), "#version 450 core\n");
}

TEST_F(ShaderLibraryTest, SolidTriangleIntoFbo) {
  constexpr int kSize = 64;
  gl::Texture color = gl::Texture::create2D(GL_RGBA8, kSize, kSize);
  gl::Framebuffer fbo = gl::Framebuffer::createWithColor(color);
  gl::Program program = buildProgram("test_solid.vert.glsl", "test_solid.frag.glsl");
  gl::VertexArray vao = gl::VertexArray::create();
  glViewport(0, 0, kSize, kSize);
  glClearColor(0, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  program.use();
  glUniform4f(program.uniform("u_color"), 1.0f, 0.5f, 0.0f, 1.0f);
  vao.bind();
  glDrawArrays(GL_TRIANGLES, 0, 3);

  std::vector<uint8_t> pixels(kSize * kSize * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, kSize, kSize, GL_RGBA, GL_UNSIGNED_BYTE, pixels.data());
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glBindVertexArray(0);
  glUseProgram(0);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);

  // The triangle covers x + y < size (GL rows, bottom-up); leave the diagonal's edge alone.
  int inside = 0, outside = 0;
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const uint8_t* p = &pixels[(y * kSize + x) * 4];
      if (x + y <= kSize - 3) {
        ASSERT_EQ(p[0], 255) << x << "," << y;
        ASSERT_NEAR(p[1], 128, 1) << x << "," << y;
        ASSERT_EQ(p[2], 0) << x << "," << y;
        ++inside;
      } else if (x + y >= kSize + 1) {
        ASSERT_EQ(p[0], 0) << x << "," << y;
        ++outside;
      }
    }
  }
  EXPECT_GT(inside, 1900);
  EXPECT_GT(outside, 1900);
}

TEST_F(ShaderLibraryTest, CompileErrorNamesFileAndLine) {
  const char* broken =
      "out vec4 frag_color;\n"
      "void main() {\n"
      "  frag_color = vec4(undeclared_thing);\n"  // line 3
      "}\n";
  try {
    buildProgramFromSources({"test_solid.vert.glsl", shaderSource("test_solid.vert.glsl")},
                            {"broken.frag.glsl", broken});
    FAIL();
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("compiling fragment shader broken.frag.glsl failed"), std::string::npos)
        << message;
    EXPECT_NE(message.find("undeclared_thing"), std::string::npos) << message;
    EXPECT_TRUE(mentionsLine(message, 3)) << message;
  }
}

TEST_F(ShaderLibraryTest, OwnVersionLineIsKeptAndLinesStillMatch) {
  const char* broken =
      "// a comment before the version line is legal\n"
      "#version 330 core\n"
      "out vec4 frag_color;\n"
      "void main() { frag_color = nope; }\n";  // line 4
  try {
    compileShader(GL_FRAGMENT_SHADER, "own_version.frag.glsl", broken);
    FAIL();
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("own_version.frag.glsl"), std::string::npos) << message;
    EXPECT_TRUE(mentionsLine(message, 4)) << message;
  }
}

TEST_F(ShaderLibraryTest, LinkErrorNamesBothFiles) {
  const char* frag =
      "in vec2 v_never_written;\n"
      "out vec4 frag_color;\n"
      "void main() { frag_color = vec4(v_never_written, 0.0, 1.0); }\n";
  try {
    buildProgramFromSources({"test_solid.vert.glsl", shaderSource("test_solid.vert.glsl")},
                            {"needs_varying.frag.glsl", frag});
    FAIL();
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("linking program test_solid.vert.glsl + needs_varying.frag.glsl"),
              std::string::npos)
        << message;
    EXPECT_NE(message.find("v_never_written"), std::string::npos) << message;
  }
}

}  // namespace
}  // namespace lapar
