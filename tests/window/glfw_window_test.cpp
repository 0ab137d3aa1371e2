// The GLFW back end under an X server (Xvfb in CI): drawing and reading back, resize, real
// synthetic input through XTest, and closing. Skips when $DISPLAY is not set.

#include "render/gl/glfw_window.h"

#include <epoxy/gl.h>
// (order matters: epoxy before GLFW)
#include <GLFW/glfw3.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "media/error.h"
#include "render/gl/gl_check.h"
#include "tests/window/x_input.h"

namespace lapar {
namespace {

bool haveDisplay() { return std::getenv("DISPLAY") != nullptr; }

// Xvfb resets itself when its last client disconnects and refuses connections meanwhile, which
// parallel tests on one display (ctest -j under one xvfb-run) hit now and then. Retry that case
// only; `xvfb-run -s -noreset` avoids it altogether.
std::unique_ptr<GlfwWindow> openRetrying(const WindowOptions& options) {
  for (int attempt = 0;; ++attempt) {
    try {
      return GlfwWindow::open(options);
    } catch (const Error& e) {
      const bool refused =
          std::string(e.what()).find("Failed to open display") != std::string::npos;
      if (!refused || attempt == 40) throw;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
}

class GlfwWindowTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!haveDisplay()) {
      GTEST_SKIP() << "$DISPLAY is not set: run under xvfb-run (./run test does)";
    }
    lock_ = std::make_unique<test::DisplayLock>();
    WindowOptions options;
    options.title = "lapar window test";
    options.width = 320;
    options.height = 240;
    options.vsync = false;  // Xvfb has no vblank; keep swaps instant
    window_ = openRetrying(options);
    // Away from where other tests' windows open (0,0, up to 1280x720), and on top.
    glfwSetWindowPos(window_->handle(), 1500, 800);
    glfwFocusWindow(window_->handle());
    x_ = std::make_unique<test::XInput>();
  }
  void TearDown() override {
    if (window_) {
      EXPECT_NO_THROW(gl::checkGl("window test"));
    }
    window_.reset();
    x_.reset();
    lock_.reset();
  }

  // Polls until `done` returns true for an event (or 3 s pass); every event lands in seen_.
  bool waitForEvent(const std::function<bool(const WindowEvent&)>& done, double seconds = 3) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < deadline) {
      glfwWaitEventsTimeout(0.02);
      for (const WindowEvent& e : window_->pollEvents()) {
        seen_.push_back(e);
        if (done(e)) return true;
      }
    }
    return false;
  }

  // Focuses the window and moves the X pointer to window coordinates (x, y).
  void pointAt(int x, int y) {
    int wx = 0, wy = 0;
    glfwGetWindowPos(window_->handle(), &wx, &wy);
    glfwFocusWindow(window_->handle());
    x_->moveTo(wx + x, wy + y);
    x_->flush();
  }

  std::unique_ptr<test::DisplayLock> lock_;
  std::unique_ptr<GlfwWindow> window_;
  std::unique_ptr<test::XInput> x_;
  std::vector<WindowEvent> seen_;
};

TEST_F(GlfwWindowTest, IsCoreProfileWithDescription) {
  const GlVersion v = window_->version();
  EXPECT_GE(v.major * 10 + v.minor, 33);
  GLint profile = 0;
  glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &profile);
  EXPECT_TRUE(profile & GL_CONTEXT_CORE_PROFILE_BIT);
  EXPECT_NE(window_->description().find("GLFW 3."), std::string::npos) << window_->description();
  std::printf("window: %s\n", window_->description().c_str());
}

TEST_F(GlfwWindowTest, ClearSwapAndReadBack) {
  int width = 0, height = 0;
  window_->framebufferSize(&width, &height);
  ASSERT_EQ(width, 320);
  ASSERT_EQ(height, 240);
  glViewport(0, 0, width, height);
  glClearColor(0.2f, 0.4f, 0.6f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  uint8_t back[4] = {};
  glReadBuffer(GL_BACK);
  glReadPixels(10, 10, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, back);
  EXPECT_NEAR(back[0], 51, 1);
  EXPECT_NEAR(back[1], 102, 1);
  EXPECT_NEAR(back[2], 153, 1);
  window_->swapBuffers();
  // What the swap put on the X server. (Reading GL_FRONT back gives zeros on Mesa's software
  // GLX (DRISW): its front buffer is not a readable copy of the window, so ask X instead.)
  glFinish();
  EXPECT_EQ(x_->windowPixel(window_->handle(), 300, 200), 0x336699ul);
}

TEST_F(GlfwWindowTest, ResizeGivesResizeEvent) {
  glfwSetWindowSize(window_->handle(), 400, 300);
  EXPECT_TRUE(waitForEvent([](const WindowEvent& e) {
    return e.type == WindowEvent::Type::kResize && e.width == 400 && e.height == 300;
  })) << "no kResize 400x300 event";
  int width = 0, height = 0;
  window_->framebufferSize(&width, &height);
  EXPECT_EQ(width, 400);
  EXPECT_EQ(height, 300);
}

TEST_F(GlfwWindowTest, XTestKeysArriveWithGlfwKeyCodes) {
  pointAt(50, 50);
  waitForEvent([](const WindowEvent&) { return false; }, 0.2);  // let focus and motion settle
  const int a = x_->keycode("a");
  const int escape = x_->keycode("Escape");
  const int shift = x_->keycode("Shift_L");
  x_->key(shift, true);
  x_->key(a, true);
  x_->key(a, false);
  x_->key(shift, false);
  x_->key(escape, true);
  x_->key(escape, false);
  x_->flush();
  ASSERT_TRUE(waitForEvent([](const WindowEvent& e) {
    return e.type == WindowEvent::Type::kKey && e.key == GLFW_KEY_ESCAPE &&
           e.action == GLFW_RELEASE;
  })) << "no Escape release arrived ("
      << seen_.size() << " events seen)";
  bool a_press_with_shift = false, a_release = false;
  for (const WindowEvent& e : seen_) {
    if (e.type != WindowEvent::Type::kKey || e.key != GLFW_KEY_A) continue;
    if (e.action == GLFW_PRESS && (e.mods & GLFW_MOD_SHIFT)) a_press_with_shift = true;
    if (e.action == GLFW_RELEASE) a_release = true;
    EXPECT_EQ(e.scancode, a);
  }
  EXPECT_TRUE(a_press_with_shift);
  EXPECT_TRUE(a_release);
}

TEST_F(GlfwWindowTest, XTestMouseArrivesAtWindowCoordinates) {
  pointAt(120, 80);
  ASSERT_TRUE(waitForEvent([](const WindowEvent& e) {
    return e.type == WindowEvent::Type::kMouseMove && e.x == 120 && e.y == 80;
  })) << "no kMouseMove to 120,80";
  x_->button(1, true);
  x_->button(1, false);
  x_->button(3, true);
  x_->button(3, false);
  x_->button(4, true);  // wheel up
  x_->button(4, false);
  x_->flush();
  ASSERT_TRUE(
      waitForEvent([](const WindowEvent& e) { return e.type == WindowEvent::Type::kScroll; }));
  int left_press = 0, left_release = 0, right_press = 0;
  for (const WindowEvent& e : seen_) {
    if (e.type != WindowEvent::Type::kMouseButton) continue;
    EXPECT_EQ(e.x, 120);
    EXPECT_EQ(e.y, 80);
    if (e.key == GLFW_MOUSE_BUTTON_LEFT && e.action == GLFW_PRESS) ++left_press;
    if (e.key == GLFW_MOUSE_BUTTON_LEFT && e.action == GLFW_RELEASE) ++left_release;
    if (e.key == GLFW_MOUSE_BUTTON_RIGHT && e.action == GLFW_PRESS) ++right_press;
  }
  EXPECT_EQ(left_press, 1);
  EXPECT_EQ(left_release, 1);
  EXPECT_EQ(right_press, 1);
  EXPECT_EQ(seen_.back().y, 1.0) << "wheel up scrolls by +1";
}

TEST_F(GlfwWindowTest, RequestCloseSetsShouldClose) {
  EXPECT_FALSE(window_->shouldClose());
  window_->requestClose();
  EXPECT_TRUE(window_->shouldClose());
}

TEST_F(GlfwWindowTest, WindowManagerCloseGivesCloseEvent) {
  x_->sendWmDelete(window_->handle());
  x_->flush();
  EXPECT_TRUE(
      waitForEvent([](const WindowEvent& e) { return e.type == WindowEvent::Type::kClose; }));
  EXPECT_TRUE(window_->shouldClose());
}

TEST(GlfwWindowNoDisplay, ErrorNamesDisplay) {
  // Needs no other window open, so that glfwInit runs again and sees the missing display.
  const char* saved = std::getenv("DISPLAY");
  const std::string display = saved != nullptr ? saved : "";
  unsetenv("DISPLAY");
  try {
    GlfwWindow::open({});
    ADD_FAILURE() << "open() worked without $DISPLAY";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("$DISPLAY is not set"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("glfwInit failed"), std::string::npos) << e.what();
  }
  if (!display.empty()) setenv("DISPLAY", display.c_str(), 1);
}

}  // namespace
}  // namespace lapar
