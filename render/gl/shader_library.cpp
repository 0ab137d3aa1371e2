#include "render/gl/shader_library.h"

#include <algorithm>
#include <string>
#include <utility>

#include "media/error.h"
#include "render/gl/gl_check.h"

namespace lapar::embedded {
extern const std::pair<std::string_view, std::string_view> kShaders[];
extern const int kShaderCount;
}  // namespace lapar::embedded

namespace lapar {
namespace {

// True when some line starts (after blanks) with "#version"; GLSL allows comments before it.
bool hasVersionDirective(std::string_view source) {
  size_t pos = 0;
  while (pos < source.size()) {
    size_t end = source.find('\n', pos);
    if (end == std::string_view::npos) end = source.size();
    std::string_view line = source.substr(pos, end - pos);
    const size_t first = line.find_first_not_of(" \t");
    if (first != std::string_view::npos && line.substr(first).starts_with("#version")) return true;
    pos = end + 1;
  }
  return false;
}

std::string infoLog(GLuint object, bool is_program) {
  GLint length = 0;
  if (is_program) {
    glGetProgramiv(object, GL_INFO_LOG_LENGTH, &length);
  } else {
    glGetShaderiv(object, GL_INFO_LOG_LENGTH, &length);
  }
  std::string log(static_cast<size_t>(std::max(length, 1)), '\0');
  GLsizei written = 0;
  if (is_program) {
    glGetProgramInfoLog(object, length, &written, log.data());
  } else {
    glGetShaderInfoLog(object, length, &written, log.data());
  }
  log.resize(static_cast<size_t>(written));
  while (!log.empty() && (log.back() == '\n' || log.back() == '\0')) log.pop_back();
  return log;
}

const char* stageName(GLenum stage) {
  if (stage == GL_VERTEX_SHADER) return "vertex";
  if (stage == GL_FRAGMENT_SHADER) return "fragment";
  if (stage == GL_GEOMETRY_SHADER) return "geometry";
  if (stage == GL_COMPUTE_SHADER) return "compute";
  return "shader";
}

}  // namespace

std::vector<std::string_view> shaderNames() {
  std::vector<std::string_view> names;
  for (int i = 0; i < embedded::kShaderCount; ++i) names.push_back(embedded::kShaders[i].first);
  return names;
}

std::string_view shaderSource(std::string_view file_name) {
  for (int i = 0; i < embedded::kShaderCount; ++i) {
    if (embedded::kShaders[i].first == file_name) return embedded::kShaders[i].second;
  }
  std::string known;
  for (std::string_view name : shaderNames())
    known += (known.empty() ? "" : ", ") + std::string(name);
  throw Error("shader '" + std::string(file_name) +
              "' is not in the shader library (known: " + (known.empty() ? "none" : known) + ")");
}

std::string_view glslVersionLine() {
  const int version = epoxy_gl_version();
  if (version >= 45) return "#version 450 core\n";
  if (version >= 41) return "#version 410 core\n";
  return "#version 330 core\n";
}

gl::Shader compileShader(GLenum stage, std::string_view name, std::string_view source,
                         std::string_view defines) {
  gl::Shader shader = gl::Shader::create(stage);
  std::string prefix;
  if (!hasVersionDirective(source))
    prefix = std::string(glslVersionLine()) + std::string(defines) + "#line 1\n";
  const GLchar* strings[] = {prefix.c_str(), source.data()};
  const GLint lengths[] = {static_cast<GLint>(prefix.size()), static_cast<GLint>(source.size())};
  glShaderSource(shader.id(), 2, strings, lengths);
  glCompileShader(shader.id());
  GLint ok = GL_FALSE;
  glGetShaderiv(shader.id(), GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE)
    throw Error("compiling " + std::string(stageName(stage)) + " shader " + std::string(name) +
                " failed:\n" + infoLog(shader.id(), false));
  return shader;
}

gl::Program buildProgramFromSources(ShaderText vertex, ShaderText fragment,
                                    std::string_view defines) {
  const gl::Shader vs = compileShader(GL_VERTEX_SHADER, vertex.name, vertex.source, defines);
  const gl::Shader fs = compileShader(GL_FRAGMENT_SHADER, fragment.name, fragment.source, defines);
  gl::Program program = gl::Program::create();
  glAttachShader(program.id(), vs.id());
  glAttachShader(program.id(), fs.id());
  glLinkProgram(program.id());
  GLint ok = GL_FALSE;
  glGetProgramiv(program.id(), GL_LINK_STATUS, &ok);
  const std::string names = std::string(vertex.name) + " + " + std::string(fragment.name);
  if (ok != GL_TRUE)
    throw Error("linking program " + names + " failed:\n" + infoLog(program.id(), true));
  // The program keeps the compiled code; the shader objects can go.
  glDetachShader(program.id(), vs.id());
  glDetachShader(program.id(), fs.id());
  gl::checkGl(("building program " + names).c_str());
  return program;
}

gl::Program buildProgram(std::string_view vertex_file, std::string_view fragment_file,
                         std::string_view defines) {
  return buildProgramFromSources({vertex_file, shaderSource(vertex_file)},
                                 {fragment_file, shaderSource(fragment_file)}, defines);
}

}  // namespace lapar
