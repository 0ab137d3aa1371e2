#pragma once
// Synthetic X input for the window tests: XTest key/button/motion events and a window manager's
// WM_DELETE_WINDOW, sent on a connection of our own to $DISPLAY. Xlib stays inside x_input.cpp
// (its macros clash with gtest). Not for production: the app never fakes input.

#include <string>

struct GLFWwindow;
struct _XDisplay;

namespace lapar::test {

// Serialises window tests that share one X display across processes (ctest -j runs them in
// parallel under one xvfb-run): synthetic input and focus would otherwise cross between them.
// An flock on /tmp/lapar-x-input<DISPLAY>.lock, held for the object's lifetime.
class DisplayLock {
 public:
  DisplayLock();
  ~DisplayLock();
  DisplayLock(const DisplayLock&) = delete;
  DisplayLock& operator=(const DisplayLock&) = delete;

 private:
  int fd_ = -1;
};

class XInput {
 public:
  XInput();  // opens $DISPLAY; throws lapar::Error when it cannot, or XTest is missing
  ~XInput();
  XInput(const XInput&) = delete;
  XInput& operator=(const XInput&) = delete;

  // The X keycode of a keysym name ("a", "Escape", "Shift_L"); what GLFW reports as scancode.
  int keycode(const std::string& keysym_name);
  void key(int keycode, bool press);
  void moveTo(int screen_x, int screen_y);
  void button(int button, bool press);  // 1 left, 2 middle, 3 right, 4/5 wheel up/down
  // What a window manager sends when the user clicks the close button.
  void sendWmDelete(GLFWwindow* window);
  void flush();
  // What the X server shows at window coordinates (x, y), as 0xRRGGBB: the swapped picture.
  unsigned long windowPixel(GLFWwindow* window, int x, int y);

 private:
  _XDisplay* display_ = nullptr;
};

}  // namespace lapar::test
