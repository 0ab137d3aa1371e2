#pragma once
// The shader library: GLSL sources from shaders/*.glsl, embedded into the binary at build time
// (cmake/embed_shaders_script.cmake), looked up by file name and built into programs.
//
// File names are "<program>.vert.glsl" / "<program>.frag.glsl". A file without a #version line
// gets the current context's ("#version 450 core" on GL >= 4.5, "410 core" on 4.1-4.4, "330 core"
// below) followed by "#line 1", so driver line numbers match the file. Errors throw lapar::Error
// naming the file and carrying the driver's info log. No caching: the caller keeps its Programs.

#include <string_view>
#include <vector>

#include "render/gl/gl_objects.h"

namespace lapar {

// The embedded source of `file_name` (e.g. "test_solid.frag.glsl"). Throws lapar::Error listing
// the known names when there is no such file.
std::string_view shaderSource(std::string_view file_name);
std::vector<std::string_view> shaderNames();

// The "#version ..." line used for sources without one, for the current context.
std::string_view glslVersionLine();

// Compiles one stage; `name` only labels errors. `defines` ("#define KIND 1\n" lines) go after
// the injected #version line, before "#line 1", for compile-time variants of one file (on
// llvmpipe, branches on uniforms run every side, so variants are much faster than uber-shaders).
// Needs a current context.
gl::Shader compileShader(GLenum stage, std::string_view name, std::string_view source,
                         std::string_view defines = {});

// Compiles and links embedded files; throws with the file name and info log on failure.
gl::Program buildProgram(std::string_view vertex_file, std::string_view fragment_file,
                         std::string_view defines = {});

// The same from sources in memory (tests, generated code); names label errors.
struct ShaderText {
  std::string_view name;
  std::string_view source;
};
gl::Program buildProgramFromSources(ShaderText vertex, ShaderText fragment,
                                    std::string_view defines = {});

}  // namespace lapar
