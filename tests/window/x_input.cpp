#include "tests/window/x_input.h"

#include <X11/Xlib.h>
#include <X11/Xutil.h>
#include <X11/extensions/XTest.h>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

#include "media/error.h"

// From <GLFW/glfw3native.h>, declared here because with GLFW_EXPOSE_NATIVE_X11 that header
// includes <X11/extensions/Xrandr.h>, which Debian's libglfw3-dev does not pull in.
extern "C" Window glfwGetX11Window(GLFWwindow* window);

namespace lapar::test {

DisplayLock::DisplayLock() {
  const char* display = std::getenv("DISPLAY");
  std::string path =
      "/tmp/lapar-x-input" + std::string(display != nullptr ? display : "") + ".lock";
  fd_ = ::open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
  if (fd_ < 0 || ::flock(fd_, LOCK_EX) != 0) throw Error("DisplayLock: cannot lock " + path);
}

DisplayLock::~DisplayLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the flock
}

XInput::XInput() : display_(XOpenDisplay(nullptr)) {
  if (display_ == nullptr) throw Error("XInput: XOpenDisplay($DISPLAY) failed");
  int event_base = 0, error_base = 0, major = 0, minor = 0;
  if (!XTestQueryExtension(display_, &event_base, &error_base, &major, &minor)) {
    XCloseDisplay(display_);
    throw Error("XInput: the X server has no XTest extension");
  }
}

XInput::~XInput() { XCloseDisplay(display_); }

int XInput::keycode(const std::string& keysym_name) {
  const KeySym keysym = XStringToKeysym(keysym_name.c_str());
  const int code = keysym == NoSymbol ? 0 : XKeysymToKeycode(display_, keysym);
  if (code == 0) throw Error("XInput: no keycode for keysym '" + keysym_name + "'");
  return code;
}

void XInput::key(int keycode, bool press) {
  XTestFakeKeyEvent(display_, static_cast<unsigned>(keycode), press ? True : False, CurrentTime);
}

void XInput::moveTo(int screen_x, int screen_y) {
  XTestFakeMotionEvent(display_, DefaultScreen(display_), screen_x, screen_y, CurrentTime);
}

void XInput::button(int button, bool press) {
  XTestFakeButtonEvent(display_, static_cast<unsigned>(button), press ? True : False, CurrentTime);
}

void XInput::sendWmDelete(GLFWwindow* window) {
  XEvent event{};
  event.xclient.type = ClientMessage;
  event.xclient.window = glfwGetX11Window(window);
  event.xclient.message_type = XInternAtom(display_, "WM_PROTOCOLS", False);
  event.xclient.format = 32;
  event.xclient.data.l[0] = static_cast<long>(XInternAtom(display_, "WM_DELETE_WINDOW", False));
  event.xclient.data.l[1] = CurrentTime;
  XSendEvent(display_, event.xclient.window, False, NoEventMask, &event);
}

void XInput::flush() { XSync(display_, False); }

unsigned long XInput::windowPixel(GLFWwindow* window, int x, int y) {
  XImage* image = XGetImage(display_, glfwGetX11Window(window), x, y, 1, 1, AllPlanes, ZPixmap);
  if (image == nullptr) throw Error("XInput: XGetImage failed");
  const unsigned long pixel = XGetPixel(image, 0, 0) & 0xFFFFFF;
  XDestroyImage(image);
  return pixel;
}

}  // namespace lapar::test
