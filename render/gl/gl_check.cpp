#include "render/gl/gl_check.h"

#include <dlfcn.h>
#include <link.h>

#include <cstring>

#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <sstream>

#include "media/error.h"

namespace lapar::gl {

std::string glErrorName(GLenum error) {
  struct Name {
    GLenum code;
    const char* name;
  };
#define LAPAR_GL_NAME(code) \
  Name { code, #code }
  static constexpr Name kNames[] = {
      LAPAR_GL_NAME(GL_NO_ERROR),
      LAPAR_GL_NAME(GL_INVALID_ENUM),
      LAPAR_GL_NAME(GL_INVALID_VALUE),
      LAPAR_GL_NAME(GL_INVALID_OPERATION),
      LAPAR_GL_NAME(GL_INVALID_FRAMEBUFFER_OPERATION),
      LAPAR_GL_NAME(GL_OUT_OF_MEMORY),
      LAPAR_GL_NAME(GL_STACK_UNDERFLOW),
      LAPAR_GL_NAME(GL_STACK_OVERFLOW),
      LAPAR_GL_NAME(GL_CONTEXT_LOST),
  };
#undef LAPAR_GL_NAME
  const char* name = "unknown GL error";
  for (const Name& n : kNames)
    if (n.code == error) name = n.name;
  char hex[16];
  std::snprintf(hex, sizeof(hex), "0x%04X", error);
  return std::string(name) + " (" + hex + ")";
}

void checkGl(const char* where) {
  std::string errors;
  // Bounded: a lost context may report GL_CONTEXT_LOST forever.
  for (int i = 0; i < 16; ++i) {
    const GLenum error = glGetError();
    if (error == GL_NO_ERROR) break;
    if (!errors.empty()) errors += ", ";
    errors += glErrorName(error);
    if (error == GL_CONTEXT_LOST) break;
  }
  if (!errors.empty()) throw Error(std::string("GL error after ") + where + ": " + errors);
}

namespace {

const char* debugSeverity(GLenum severity) {
  if (severity == GL_DEBUG_SEVERITY_HIGH) return "high";
  if (severity == GL_DEBUG_SEVERITY_MEDIUM) return "medium";
  if (severity == GL_DEBUG_SEVERITY_LOW) return "low";
  return "note";
}

void GLAPIENTRY debugCallback(GLenum /*source*/, GLenum /*type*/, GLuint id, GLenum severity,
                              GLsizei length, const GLchar* message, const void* /*user*/) {
  std::fprintf(stderr, "[GL %s %u] %.*s\n", debugSeverity(severity), id,
               length < 0 ? static_cast<int>(std::char_traits<char>::length(message)) : length,
               message);
}

}  // namespace

void installDebugOutput() {
  if (epoxy_gl_version() < 43 && !epoxy_has_gl_extension("GL_KHR_debug")) return;
  glEnable(GL_DEBUG_OUTPUT);
  glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);  // messages on the thread and call that caused them
  glDebugMessageCallback(debugCallback, nullptr);
  glDebugMessageControl(GL_DONT_CARE, GL_DONT_CARE, GL_DONT_CARE, 0, nullptr, GL_TRUE);
}

namespace {

// The table of driver quirks. Keep each entry's description precise enough that someone can
// check whether a newer driver still needs it.
std::vector<Workaround> makeTable() {
  return {
      // Mesa's eglTerminate (and GLX's teardown under glfwTerminate) dlcloses its driver
      // (swrast_dri.so, with LLVM, for llvmpipe). Memory the driver keeps in its globals (shader
      // variants from the first draw) then looks leaked to LeakSanitizer at exit, in unnamed
      // frames no suppression can match, and every re-created display loads the driver and
      // LLVM again. lapar pins the driver (RTLD_NODELETE) once a context has loaded it. Seen
      // with Mesa 22.3.6; used by egl_context.cpp and glfw_window.cpp.
      {"mesa-keep-driver-loaded",
       "keep Mesa's driver mapped after eglTerminate / glfwTerminate (no false leaks, no reloads)",
       true},
  };
}

struct Registry {
  std::mutex mutex;
  std::vector<Workaround> table = makeTable();
  Registry() {
    const char* env = std::getenv("LAPAR_GL_DISABLE_WORKAROUNDS");
    if (env == nullptr) return;
    std::stringstream list(env);
    std::string name;
    while (std::getline(list, name, ',')) {
      for (auto& w : table)
        if (name == w.name) w.enabled = false;
    }
  }
  Workaround& find(std::string_view name) {
    for (auto& w : table)
      if (name == w.name) return w;
    std::string known;
    for (const auto& w : table) known += std::string(known.empty() ? "" : ", ") + w.name;
    throw Error("unknown GL workaround '" + std::string(name) +
                "' (known: " + (known.empty() ? "none" : known) + ")");
  }
};

Registry& registry() {
  static Registry instance;
  return instance;
}

}  // namespace

std::vector<Workaround> workarounds() {
  std::lock_guard lock(registry().mutex);
  return registry().table;
}

bool workaroundEnabled(std::string_view name) {
  std::lock_guard lock(registry().mutex);
  return registry().find(name).enabled;
}

void setWorkaroundEnabled(std::string_view name, bool enabled) {
  std::lock_guard lock(registry().mutex);
  registry().find(name).enabled = enabled;
}

void keepMesaDriverLoaded(const char* vendor) {
  if (vendor == nullptr || std::strstr(vendor, "Mesa") == nullptr) return;
  if (!workaroundEnabled("mesa-keep-driver-loaded")) return;
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void*) {
        const char* name = info->dlpi_name;
        if (name != nullptr && (std::strstr(name, "_dri.so") || std::strstr(name, "libgallium")))
          dlopen(name, RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);  // a reference never dropped
        return 0;
      },
      nullptr);
}

}  // namespace lapar::gl
