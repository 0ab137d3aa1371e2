#pragma once
// GlContext: an OpenGL context that render/ draws with. render/ never creates windows itself;
// it receives a context through this interface. One file per back end:
//   egl_context.cpp  - headless: EGL_EXT_platform_device first, then EGL_MESA_platform_surfaceless
//   glfw_window.cpp  - a window (GLFW) with resize, vsync, key and mouse events
// libepoxy resolves GL functions for both.

#include <functional>
#include <memory>
#include <string>

namespace lapar {

struct GlVersion {
  int major = 0;
  int minor = 0;
};

struct GlContextOptions {
  GlVersion want{4, 5};     // tried first
  GlVersion minimum{3, 3};  // fallback floor; below it creation fails with an error
  bool debug = false;       // GL_KHR_debug messages to stderr
};

class GlContext {
 public:
  virtual ~GlContext() = default;
  virtual void makeCurrent() = 0;
  virtual void doneCurrent() = 0;
  virtual GlVersion version() const = 0;
  // e.g. "OpenGL 4.5 (Core Profile) Mesa 22.3.6, llvmpipe (LLVM 15.0.6, 256 bits), EGL surfaceless"
  virtual std::string description() const = 0;
};

// Headless EGL context, current on the calling thread on return. Throws lapar::Error naming the
// EGL call and the eglGetError() code when every platform fails.
std::unique_ptr<GlContext> createHeadlessContext(const GlContextOptions& options = {});

}  // namespace lapar
