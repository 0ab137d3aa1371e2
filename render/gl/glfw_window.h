#pragma once
// GlfwWindow: a desktop window with an OpenGL context (GLFW 3.3). Resize, vsync, key and mouse
// events are handed to the app through an event queue polled on the GL thread.

#include <deque>
#include <memory>
#include <string>

#include "render/gl/gl_context.h"

struct GLFWwindow;

namespace lapar {

struct WindowOptions {
  std::string title = "lapar";
  int width = 1280;
  int height = 720;
  bool vsync = true;
  bool visible = true;
  bool resizable = true;
  GlContextOptions gl;
};

struct WindowEvent {
  enum class Type { kKey, kMouseButton, kMouseMove, kScroll, kResize, kClose };
  Type type = Type::kKey;
  int key = 0;         // GLFW key code (GLFW_KEY_*), or mouse button
  int scancode = 0;
  int action = 0;      // GLFW_PRESS / GLFW_RELEASE / GLFW_REPEAT
  int mods = 0;
  double x = 0, y = 0; // cursor position (window coordinates) or scroll offsets
  int width = 0, height = 0;  // kResize: new framebuffer size in pixels
};

class GlfwWindow final : public GlContext {
 public:
  // Throws lapar::Error when there is no display (names $DISPLAY) or the context fails.
  static std::unique_ptr<GlfwWindow> open(const WindowOptions& options);
  ~GlfwWindow() override;

  void makeCurrent() override;
  void doneCurrent() override;
  GlVersion version() const override;
  std::string description() const override;

  void swapBuffers();
  // Polls GLFW and moves new events into the queue; returns the events since the last call.
  std::deque<WindowEvent> pollEvents();
  bool shouldClose() const;
  void requestClose();
  void framebufferSize(int* width, int* height) const;
  void setTitle(const std::string& title);
  GLFWwindow* handle() const { return window_; }

 private:
  GlfwWindow() = default;
  GLFWwindow* window_ = nullptr;
  GlVersion version_;
  std::string description_;  // queried once at open, while the context is current
  std::deque<WindowEvent> events_;
  friend struct GlfwCallbacks;
};

}  // namespace lapar
