#pragma once
// GL error checking and named driver workarounds.
//
// checkGl(where) turns pending glGetError() codes into a lapar::Error; call it at the end of a
// phase (after creating a program, after a frame), not after every GL call.
//
// Workarounds (STYLE.md item 11): every driver quirk lapar works around is a named, commented
// entry in the table in gl_check.cpp, looked up with workaroundEnabled("name") at the one place
// that needs it. Each can be switched off for testing a driver fix:
//   LAPAR_GL_DISABLE_WORKAROUNDS=name1,name2   (read once, at first use)
// This header does not detect drivers; the call site checks the GL_RENDERER it cares about.

#include <epoxy/gl.h>

#include <string>
#include <string_view>
#include <vector>

namespace lapar::gl {

// "GL_INVALID_ENUM (0x0500)"; unknown codes give "unknown GL error (0x....)".
std::string glErrorName(GLenum error);

// Throws lapar::Error "GL error after <where>: GL_INVALID_VALUE (0x0501)[, ...]" when glGetError()
// reports anything (all pending codes are drained and listed). Needs a current context.
void checkGl(const char* where);

// Installs a GL_KHR_debug callback that prints driver messages to stderr (no-op when the
// context has neither GL 4.3 nor GL_KHR_debug). Needs a current context.
void installDebugOutput();

struct Workaround {
  const char* name;         // kebab-case, "<driver>-<what>"
  const char* description;  // what the driver does wrong and what lapar does instead
  bool enabled;
};

// All known workarounds with their current state.
std::vector<Workaround> workarounds();
// True when the named workaround is known and not disabled. An unknown name throws
// lapar::Error (a typo must not silently turn a workaround off).
bool workaroundEnabled(std::string_view name);
// Switches a workaround on or off for this process (tests, command-line flags).
void setWorkaroundEnabled(std::string_view name, bool enabled);

// The "mesa-keep-driver-loaded" workaround: when `vendor` names Mesa, pins every loaded Mesa
// driver library (RTLD_NODELETE) so eglTerminate / glfwTerminate cannot unload it. Call once a
// context of that driver exists.
void keepMesaDriverLoaded(const char* vendor);

}  // namespace lapar::gl
