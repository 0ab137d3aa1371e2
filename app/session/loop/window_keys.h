#pragma once
// The lesson's keys from a GLFW window: `lapar play` and `lapar render --window` hand the keys
// a trainee presses to the lesson under the names lesson files use ("space", "n", "f1", ...).

#include <string>
#include <vector>

namespace lapar {

class GlfwWindow;

// GLFW key -> the lesson's key name ("" for keys lessons do not name).
std::string lessonKeyName(int glfw_key);

struct WindowInput {
  std::vector<std::string> keys;  // lesson key names, in the order pressed
  bool quit = false;              // Esc, or the window was asked to close
};
// The input since the last call.
WindowInput pollWindowInput(GlfwWindow& window);

}  // namespace lapar
