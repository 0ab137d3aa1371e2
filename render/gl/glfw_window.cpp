// GlContext in a GLFW window. glfwInit/glfwTerminate are refcounted over open windows; GLFW's
// errors are captured by the error callback (per thread) and turned into lapar::Error. GLFW
// wants its calls on the main thread; the app opens and polls the window on its GL thread,
// which is then the main thread.

#include "render/gl/glfw_window.h"

// epoxy must come before GLFW so GLFW does not pull in the system GL header.
#include <epoxy/gl.h>
// (order matters)
#include <GLFW/glfw3.h>

#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <utility>
#include <vector>

#include "media/error.h"
#include "render/gl/gl_check.h"

namespace lapar {
namespace {

thread_local std::string t_last_glfw_error;

const char* glfwErrorName(int code) {
#define LAPAR_GLFW_NAME(code) std::pair<int, const char*>(code, #code)
  static constexpr std::pair<int, const char*> kNames[] = {
      LAPAR_GLFW_NAME(GLFW_NOT_INITIALIZED),     LAPAR_GLFW_NAME(GLFW_NO_CURRENT_CONTEXT),
      LAPAR_GLFW_NAME(GLFW_INVALID_ENUM),        LAPAR_GLFW_NAME(GLFW_INVALID_VALUE),
      LAPAR_GLFW_NAME(GLFW_OUT_OF_MEMORY),       LAPAR_GLFW_NAME(GLFW_API_UNAVAILABLE),
      LAPAR_GLFW_NAME(GLFW_VERSION_UNAVAILABLE), LAPAR_GLFW_NAME(GLFW_PLATFORM_ERROR),
      LAPAR_GLFW_NAME(GLFW_FORMAT_UNAVAILABLE),  LAPAR_GLFW_NAME(GLFW_NO_WINDOW_CONTEXT),
  };
#undef LAPAR_GLFW_NAME
  for (const auto& [c, name] : kNames)
    if (c == code) return name;
  return "unknown GLFW error";
}

// "X11: The DISPLAY environment variable is missing (GLFW_PLATFORM_ERROR 0x10008)"
void onGlfwError(int code, const char* description) {
  char hex[16];
  std::snprintf(hex, sizeof(hex), "0x%05X", static_cast<unsigned>(code));
  t_last_glfw_error = std::string(description != nullptr ? description : "?") + " (" +
                      glfwErrorName(code) + " " + hex + ")";
}

// The last error GLFW reported on this thread, cleared.
std::string takeGlfwError() {
  std::string error = std::exchange(t_last_glfw_error, {});
  return error.empty() ? "no GLFW error reported" : error;
}

std::mutex g_init_mutex;
int g_init_count = 0;

std::string displayText() {
  const char* display = std::getenv("DISPLAY");
  return display != nullptr ? "$DISPLAY is '" + std::string(display) + "'" : "$DISPLAY is not set";
}

void acquireGlfw() {
  std::lock_guard lock(g_init_mutex);
  if (g_init_count == 0) {
    glfwSetErrorCallback(onGlfwError);
    t_last_glfw_error.clear();
    if (glfwInit() != GLFW_TRUE)
      throw Error("GlfwWindow::open: glfwInit failed: " + takeGlfwError() + "; " + displayText());
  }
  ++g_init_count;
}

void releaseGlfw() {
  std::lock_guard lock(g_init_mutex);
  if (--g_init_count == 0) glfwTerminate();
}

}  // namespace

// GLFW's C callbacks, forwarding into the window's event queue.
struct GlfwCallbacks {
  static GlfwWindow& self(GLFWwindow* w) {
    return *static_cast<GlfwWindow*>(glfwGetWindowUserPointer(w));
  }
  static void push(GLFWwindow* w, WindowEvent event) { self(w).events_.push_back(event); }

  static void key(GLFWwindow* w, int key, int scancode, int action, int mods) {
    push(w, {.type = WindowEvent::Type::kKey,
             .key = key,
             .scancode = scancode,
             .action = action,
             .mods = mods});
  }
  static void mouseButton(GLFWwindow* w, int button, int action, int mods) {
    WindowEvent e{
        .type = WindowEvent::Type::kMouseButton, .key = button, .action = action, .mods = mods};
    glfwGetCursorPos(w, &e.x, &e.y);
    push(w, e);
  }
  static void cursorPos(GLFWwindow* w, double x, double y) {
    push(w, {.type = WindowEvent::Type::kMouseMove, .x = x, .y = y});
  }
  static void scroll(GLFWwindow* w, double dx, double dy) {
    push(w, {.type = WindowEvent::Type::kScroll, .x = dx, .y = dy});
  }
  static void framebufferSize(GLFWwindow* w, int width, int height) {
    push(w, {.type = WindowEvent::Type::kResize, .width = width, .height = height});
  }
  static void close(GLFWwindow* w) { push(w, {.type = WindowEvent::Type::kClose}); }

  static void install(GLFWwindow* w, GlfwWindow* window) {
    glfwSetWindowUserPointer(w, window);
    glfwSetKeyCallback(w, key);
    glfwSetMouseButtonCallback(w, mouseButton);
    glfwSetCursorPosCallback(w, cursorPos);
    glfwSetScrollCallback(w, scroll);
    glfwSetFramebufferSizeCallback(w, framebufferSize);
    glfwSetWindowCloseCallback(w, close);
  }
};

namespace {

GLFWwindow* createWindow(const WindowOptions& options) {
  std::string tried;
  for (GlVersion v : versionsToTry(options.gl)) {
    glfwDefaultWindowHints();
    glfwWindowHint(GLFW_CLIENT_API, GLFW_OPENGL_API);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, v.major);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, v.minor);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_OPENGL_DEBUG_CONTEXT, options.gl.debug ? GLFW_TRUE : GLFW_FALSE);
    glfwWindowHint(GLFW_VISIBLE, options.visible ? GLFW_TRUE : GLFW_FALSE);
    glfwWindowHint(GLFW_RESIZABLE, options.resizable ? GLFW_TRUE : GLFW_FALSE);
    GLFWwindow* window =
        glfwCreateWindow(options.width, options.height, options.title.c_str(), nullptr, nullptr);
    if (window != nullptr) return window;
    tried += (tried.empty() ? "" : "; ") + std::to_string(v.major) + "." + std::to_string(v.minor) +
             ": " + takeGlfwError();
  }
  throw Error(
      "GlfwWindow::open: glfwCreateWindow (" + std::to_string(options.width) + "x" +
      std::to_string(options.height) + ", OpenGL core " + std::to_string(options.gl.want.major) +
      "." + std::to_string(options.gl.want.minor) + " down to " +
      std::to_string(options.gl.minimum.major) + "." + std::to_string(options.gl.minimum.minor) +
      ") failed: " + (tried.empty() ? "no version in range" : tried) + "; " + displayText());
}

}  // namespace

std::unique_ptr<GlfwWindow> GlfwWindow::open(const WindowOptions& options) {
  acquireGlfw();
  std::unique_ptr<GlfwWindow> window(new GlfwWindow());
  try {
    window->window_ = createWindow(options);
  } catch (...) {
    releaseGlfw();  // the destructor only releases when a window exists
    throw;
  }
  GlfwCallbacks::install(window->window_, window.get());
  window->makeCurrent();
  glfwSwapInterval(options.vsync ? 1 : 0);
  glGetIntegerv(GL_MAJOR_VERSION, &window->version_.major);
  glGetIntegerv(GL_MINOR_VERSION, &window->version_.minor);
  auto str = [](GLenum name) {
    const auto* s = reinterpret_cast<const char*>(glGetString(name));
    return std::string(s != nullptr ? s : "?");
  };
  window->description_ =
      "OpenGL " + str(GL_VERSION) + ", " + str(GL_RENDERER) + ", GLFW " + glfwGetVersionString();
  gl::keepMesaDriverLoaded(reinterpret_cast<const char*>(glGetString(GL_VERSION)));
  if (options.gl.debug) gl::installDebugOutput();
  return window;
}

GlfwWindow::~GlfwWindow() {
  if (window_ == nullptr) return;
  if (glfwGetCurrentContext() == window_) glfwMakeContextCurrent(nullptr);
  glfwDestroyWindow(window_);
  releaseGlfw();
}

void GlfwWindow::makeCurrent() { glfwMakeContextCurrent(window_); }

void GlfwWindow::doneCurrent() { glfwMakeContextCurrent(nullptr); }

GlVersion GlfwWindow::version() const { return version_; }

std::string GlfwWindow::description() const { return description_; }

void GlfwWindow::swapBuffers() { glfwSwapBuffers(window_); }

std::deque<WindowEvent> GlfwWindow::pollEvents() {
  glfwPollEvents();
  return std::exchange(events_, {});
}

bool GlfwWindow::shouldClose() const { return glfwWindowShouldClose(window_) == GLFW_TRUE; }

void GlfwWindow::requestClose() { glfwSetWindowShouldClose(window_, GLFW_TRUE); }

void GlfwWindow::framebufferSize(int* width, int* height) const {
  glfwGetFramebufferSize(window_, width, height);
}

void GlfwWindow::setTitle(const std::string& title) { glfwSetWindowTitle(window_, title.c_str()); }

}  // namespace lapar
