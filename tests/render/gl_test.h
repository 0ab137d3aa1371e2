#pragma once
// GL test tier support (Magnum's *GLTest pattern): one headless EGL context per test
// executable, made current before each test; every test ends with a GL error check.
// Requires Mesa llvmpipe or another EGL driver; never opens a window.

#include <gtest/gtest.h>

#include "render/gl/gl_context.h"

namespace lapar::test {

// Created on first use, destroyed after the last test (gtest environment TearDown).
GlContext& sharedGlContext();

class GlTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;  // fails the test when glGetError() reports anything
};

}  // namespace lapar::test
