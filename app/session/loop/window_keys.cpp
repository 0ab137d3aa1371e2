#include "app/session/loop/window_keys.h"

#include <GLFW/glfw3.h>

#include "render/gl/glfw_window.h"

namespace lapar {

std::string lessonKeyName(int key) {
  if (key >= GLFW_KEY_A && key <= GLFW_KEY_Z)
    return std::string(1, static_cast<char>('a' + key - GLFW_KEY_A));
  if (key >= GLFW_KEY_0 && key <= GLFW_KEY_9)
    return std::string(1, static_cast<char>('0' + key - GLFW_KEY_0));
  if (key >= GLFW_KEY_F1 && key <= GLFW_KEY_F12)
    return "f" + std::to_string(key - GLFW_KEY_F1 + 1);
  switch (key) {
    case GLFW_KEY_SPACE: return "space";
    case GLFW_KEY_ENTER: return "enter";
    case GLFW_KEY_TAB: return "tab";
    case GLFW_KEY_BACKSPACE: return "backspace";
    case GLFW_KEY_LEFT: return "left";
    case GLFW_KEY_RIGHT: return "right";
    case GLFW_KEY_UP: return "up";
    case GLFW_KEY_DOWN: return "down";
    case GLFW_KEY_PAGE_UP: return "page_up";
    case GLFW_KEY_PAGE_DOWN: return "page_down";
    case GLFW_KEY_HOME: return "home";
    case GLFW_KEY_END: return "end";
    default: return "";
  }
}

WindowInput pollWindowInput(GlfwWindow& window) {
  WindowInput input;
  for (const WindowEvent& e : window.pollEvents()) {
    if (e.type == WindowEvent::Type::kClose) input.quit = true;
    if (e.type != WindowEvent::Type::kKey || e.action != GLFW_PRESS) continue;
    if (e.key == GLFW_KEY_ESCAPE) input.quit = true;
    const std::string name = lessonKeyName(e.key);
    if (!name.empty()) input.keys.push_back(name);
  }
  return input;
}

}  // namespace lapar
