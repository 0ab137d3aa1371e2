#pragma once
// GlContext: an OpenGL context that render/ draws with. render/ never creates windows itself;
// it receives a context through this interface. One file per back end:
//   egl_context.cpp  - headless: EGL_EXT_platform_device first, then EGL_MESA_platform_surfaceless
//   glfw_window.cpp  - a window (GLFW) with resize, vsync, key and mouse events
// libepoxy resolves GL functions for both.

#include <functional>
#include <memory>
#include <string>
#include <vector>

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

// The desktop GL versions with a core profile from options.want down to options.minimum,
// newest first: the order in which a context is asked for.
inline std::vector<GlVersion> versionsToTry(const GlContextOptions& options) {
  constexpr GlVersion kCoreVersions[] = {{4, 6}, {4, 5}, {4, 4}, {4, 3}, {4, 2},
                                         {4, 1}, {4, 0}, {3, 3}, {3, 2}};
  const auto number = [](GlVersion v) { return v.major * 10 + v.minor; };
  std::vector<GlVersion> out;
  for (GlVersion v : kCoreVersions)
    if (number(v) <= number(options.want) && number(v) >= number(options.minimum)) out.push_back(v);
  return out;
}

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
