// Headless GlContext on EGL: EGL_EXT_platform_device (each device in turn), then
// EGL_MESA_platform_surfaceless. No surface is created: everything renders into FBOs
// (EGL_KHR_surfaceless_context). Displays are shared between contexts and refcounted, because
// eglGetPlatformDisplay returns the same EGLDisplay for the same device and eglTerminate would
// pull it from under every other context on it.

#include <dlfcn.h>
#include <epoxy/egl.h>
#include <epoxy/gl.h>
#include <link.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "media/error.h"
#include "render/gl/gl_check.h"
#include "render/gl/gl_context.h"

namespace lapar {
namespace {

std::string eglErrorName(EGLint error) {
  struct Name {
    EGLint code;
    const char* name;
  };
#define LAPAR_EGL_NAME(code) \
  Name { code, #code }
  static constexpr Name kNames[] = {
      LAPAR_EGL_NAME(EGL_SUCCESS),           LAPAR_EGL_NAME(EGL_NOT_INITIALIZED),
      LAPAR_EGL_NAME(EGL_BAD_ACCESS),        LAPAR_EGL_NAME(EGL_BAD_ALLOC),
      LAPAR_EGL_NAME(EGL_BAD_ATTRIBUTE),     LAPAR_EGL_NAME(EGL_BAD_CONFIG),
      LAPAR_EGL_NAME(EGL_BAD_CONTEXT),       LAPAR_EGL_NAME(EGL_BAD_CURRENT_SURFACE),
      LAPAR_EGL_NAME(EGL_BAD_DISPLAY),       LAPAR_EGL_NAME(EGL_BAD_MATCH),
      LAPAR_EGL_NAME(EGL_BAD_NATIVE_PIXMAP), LAPAR_EGL_NAME(EGL_BAD_NATIVE_WINDOW),
      LAPAR_EGL_NAME(EGL_BAD_PARAMETER),     LAPAR_EGL_NAME(EGL_BAD_SURFACE),
      LAPAR_EGL_NAME(EGL_CONTEXT_LOST),      LAPAR_EGL_NAME(EGL_BAD_DEVICE_EXT),
  };
#undef LAPAR_EGL_NAME
  const char* name = "unknown EGL error";
  for (const Name& n : kNames)
    if (n.code == error) name = n.name;
  char hex[16];
  std::snprintf(hex, sizeof(hex), "0x%04X", static_cast<unsigned>(error));
  return std::string(name) + " (" + hex + ")";
}

// "eglInitialize(surfaceless display) failed: EGL_NOT_INITIALIZED (0x3001)"
[[noreturn]] void throwEgl(const std::string& call) {
  throw Error(call + " failed: " + eglErrorName(eglGetError()));
}

bool hasExtension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const size_t len = std::strlen(name);
  for (const char* p = std::strstr(list, name); p != nullptr; p = std::strstr(p + len, name)) {
    const bool starts = p == list || p[-1] == ' ';
    const bool ends = p[len] == '\0' || p[len] == ' ';
    if (starts && ends) return true;
  }
  return false;
}

bool hasClientExtension(const char* name) {
  // Without EGL_EXT_client_extensions this returns NULL (and sets an error we discard).
  const char* list = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (list == nullptr) eglGetError();
  return hasExtension(list, name);
}

// ---- refcounted displays ----

struct DisplayRefs {
  std::mutex mutex;
  std::map<EGLDisplay, int> count;
};

DisplayRefs& displayRefs() {
  static DisplayRefs refs;
  return refs;
}

// Initializes `display` on its first user; `what` names it in errors.
void acquireDisplay(EGLDisplay display, const std::string& what) {
  std::lock_guard lock(displayRefs().mutex);
  int& count = displayRefs().count[display];
  if (count == 0) {
    EGLint major = 0, minor = 0;
    if (!eglInitialize(display, &major, &minor)) {
      displayRefs().count.erase(display);
      throwEgl("eglInitialize(" + what + ")");
    }
    gl::keepMesaDriverLoaded(eglQueryString(display, EGL_VENDOR));
  }
  ++count;
}

// Terminates `display` when its last user lets go.
void releaseDisplay(EGLDisplay display) {
  std::lock_guard lock(displayRefs().mutex);
  auto it = displayRefs().count.find(display);
  if (it == displayRefs().count.end()) return;
  if (--it->second == 0) {
    eglTerminate(display);
    displayRefs().count.erase(it);
  }
}

// ---- the context ----

class EglContext final : public GlContext {
 public:
  EglContext(EGLDisplay display, std::string platform)
      : display_(display), platform_(std::move(platform)) {}
  ~EglContext() override;

  void create(const GlContextOptions& options);
  void makeCurrent() override;
  void doneCurrent() override;
  GlVersion version() const override { return version_; }
  std::string description() const override { return description_; }

 private:
  EGLConfig chooseConfig();
  EGLContext createAtVersion(EGLConfig config, GlVersion v, bool debug);
  void queryVersionAndDescription();

  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  std::string platform_;
  GlVersion version_;
  std::string description_;
};

EglContext::~EglContext() {
  if (context_ != EGL_NO_CONTEXT) {
    if (eglGetCurrentContext() == context_)
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
  }
  releaseDisplay(display_);
}

EGLConfig EglContext::chooseConfig() {
  const char* extensions = eglQueryString(display_, EGL_EXTENSIONS);
  if (!hasExtension(extensions, "EGL_KHR_surfaceless_context"))
    throw Error(platform_ + ": EGL_KHR_surfaceless_context is not supported");
  if (hasExtension(extensions, "EGL_KHR_no_config_context")) return EGL_NO_CONFIG_KHR;
  // We never create a surface, but some drivers only hand out GL configs with a surface type.
  const EGLint attribs[] = {EGL_RENDERABLE_TYPE,
                            EGL_OPENGL_BIT,
                            EGL_SURFACE_TYPE,
                            EGL_PBUFFER_BIT,
                            EGL_RED_SIZE,
                            8,
                            EGL_GREEN_SIZE,
                            8,
                            EGL_BLUE_SIZE,
                            8,
                            EGL_ALPHA_SIZE,
                            8,
                            EGL_NONE};
  EGLConfig config = nullptr;
  EGLint count = 0;
  if (!eglChooseConfig(display_, attribs, &config, 1, &count))
    throwEgl("eglChooseConfig(" + platform_ + ")");
  if (count == 0) throw Error("eglChooseConfig(" + platform_ + "): no RGBA8 OpenGL config");
  return config;
}

EGLContext EglContext::createAtVersion(EGLConfig config, GlVersion v, bool debug) {
  const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                            v.major,
                            EGL_CONTEXT_MINOR_VERSION,
                            v.minor,
                            EGL_CONTEXT_OPENGL_PROFILE_MASK,
                            EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                            EGL_CONTEXT_OPENGL_DEBUG,
                            debug ? EGL_TRUE : EGL_FALSE,
                            EGL_NONE};
  return eglCreateContext(display_, config, EGL_NO_CONTEXT, attribs);
}

void EglContext::create(const GlContextOptions& options) {
  if (!eglBindAPI(EGL_OPENGL_API)) throwEgl("eglBindAPI(EGL_OPENGL_API)");
  const EGLConfig config = chooseConfig();
  std::string tried;
  for (GlVersion v : versionsToTry(options)) {
    context_ = createAtVersion(config, v, options.debug);
    if (context_ != EGL_NO_CONTEXT) break;
    tried += (tried.empty() ? "" : ", ") + std::to_string(v.major) + "." + std::to_string(v.minor) +
             ": " + eglErrorName(eglGetError());
  }
  if (context_ == EGL_NO_CONTEXT) {
    throw Error("eglCreateContext(" + platform_ + ") failed for every OpenGL core version from " +
                std::to_string(options.want.major) + "." + std::to_string(options.want.minor) +
                " down to " + std::to_string(options.minimum.major) + "." +
                std::to_string(options.minimum.minor) + " (" +
                (tried.empty() ? "no version in range" : tried) + ")");
  }
  makeCurrent();
  queryVersionAndDescription();
  if (options.debug) gl::installDebugOutput();
}

void EglContext::queryVersionAndDescription() {
  glGetIntegerv(GL_MAJOR_VERSION, &version_.major);
  glGetIntegerv(GL_MINOR_VERSION, &version_.minor);
  auto str = [](GLenum name) {
    const auto* s = reinterpret_cast<const char*>(glGetString(name));
    return std::string(s != nullptr ? s : "?");
  };
  description_ = "OpenGL " + str(GL_VERSION) + ", " + str(GL_RENDERER) + ", " + platform_;
}

void EglContext::makeCurrent() {
  if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
    throwEgl("eglMakeCurrent(" + platform_ + ")");
}

void EglContext::doneCurrent() {
  if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT))
    throwEgl("eglMakeCurrent(" + platform_ + ", EGL_NO_CONTEXT)");
}

// Initializes `display`, creates the context on it; the display ref is dropped on failure.
std::unique_ptr<GlContext> createOn(EGLDisplay display, const std::string& platform,
                                    const GlContextOptions& options) {
  acquireDisplay(display, platform + " display");
  auto context = std::make_unique<EglContext>(display, platform);  // owns the display ref now
  context->create(options);
  return context;
}

// "EGL device 0 (/dev/dri/renderD128)" or "EGL device 1 (software)".
std::string deviceName(EGLDeviceEXT device, int index) {
  std::string name = "EGL device " + std::to_string(index);
  if (!hasClientExtension("EGL_EXT_device_query")) return name;
  const char* extensions = eglQueryDeviceStringEXT(device, EGL_EXTENSIONS);
  if (hasExtension(extensions, "EGL_EXT_device_drm")) {
    const char* file = eglQueryDeviceStringEXT(device, EGL_DRM_DEVICE_FILE_EXT);
    if (file != nullptr) return name + " (" + file + ")";
  }
  if (hasExtension(extensions, "EGL_MESA_device_software")) return name + " (software)";
  return name;
}

void tryDevices(const GlContextOptions& options, std::unique_ptr<GlContext>& out,
                std::vector<std::string>& failures) {
  if (!hasClientExtension("EGL_EXT_platform_device") ||
      !hasClientExtension("EGL_EXT_device_enumeration")) {
    failures.push_back("EGL_EXT_platform_device: not supported by this libEGL");
    return;
  }
  constexpr EGLint kMaxDevices = 16;
  EGLDeviceEXT devices[kMaxDevices];
  EGLint count = 0;
  if (!eglQueryDevicesEXT(kMaxDevices, devices, &count)) {
    failures.push_back("EGL_EXT_platform_device: eglQueryDevicesEXT failed: " +
                       eglErrorName(eglGetError()));
    return;
  }
  if (count == 0) failures.push_back("EGL_EXT_platform_device: no devices");
  for (EGLint i = 0; i < count && !out; ++i) {
    const std::string name = deviceName(devices[i], i);
    try {
      EGLDisplay display = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
      if (display == EGL_NO_DISPLAY) throwEgl("eglGetPlatformDisplayEXT(" + name + ")");
      out = createOn(display, name, options);
    } catch (const Error& e) {
      failures.push_back(name + ": " + e.what());
    }
  }
}

void trySurfaceless(const GlContextOptions& options, std::unique_ptr<GlContext>& out,
                    std::vector<std::string>& failures) {
  const std::string name = "EGL surfaceless";
  if (!hasClientExtension("EGL_MESA_platform_surfaceless")) {
    failures.push_back(name + ": EGL_MESA_platform_surfaceless not supported by this libEGL");
    return;
  }
  try {
    EGLDisplay display =
        eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display == EGL_NO_DISPLAY) throwEgl("eglGetPlatformDisplayEXT(surfaceless display)");
    out = createOn(display, name, options);
  } catch (const Error& e) {
    failures.push_back(name + ": " + e.what());
  }
}

}  // namespace

std::unique_ptr<GlContext> createHeadlessContext(const GlContextOptions& options) {
  // LAPAR_EGL_PLATFORM=device|surfaceless restricts the search to one platform (debugging a
  // driver whose device platform misbehaves, and testing both paths on one machine).
  const char* only = std::getenv("LAPAR_EGL_PLATFORM");
  const std::string platform = only != nullptr ? only : "";
  if (!platform.empty() && platform != "device" && platform != "surfaceless")
    throw UsageError("LAPAR_EGL_PLATFORM must be 'device' or 'surfaceless', not '" + platform +
                     "'");
  std::unique_ptr<GlContext> context;
  std::vector<std::string> failures;
  if (platform != "surfaceless") tryDevices(options, context, failures);
  if (!context && platform != "device") trySurfaceless(options, context, failures);
  if (context) return context;
  std::string message = "createHeadlessContext: no EGL platform gave an OpenGL context:";
  for (const auto& f : failures) message += "\n  " + f;
  throw Error(message);
}

}  // namespace lapar
