#pragma once
// lapar's error policy: every module boundary (FFmpeg, EGL/GL, file I/O, lesson parsing) throws
// lapar::Error whose message says what failed, where (file, frame, JSON path) and why.
// The app catches it at the top and maps it to exit code 1.

#include <stdexcept>
#include <string>

namespace lapar {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A request the user got wrong (bad option value, unknown codec); the app maps it to exit code 2.
class UsageError : public Error {
 public:
  using Error::Error;
};

}  // namespace lapar
