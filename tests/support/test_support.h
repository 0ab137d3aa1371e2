#pragma once
// Helpers shared by every test tier: scratch folders, running the lapar binary, sample data
// from Debian packages. Tests never read ../shared/.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace lapar::test {

// A fresh folder under the build tree (removed first if it exists), named after the test.
std::filesystem::path scratchDir(const std::string& name);

// For data shared by a test suite (SetUpTestSuite): ctest runs every test in its own process,
// several at once, so each process gets its own folder (the name plus the process id).
std::filesystem::path suiteScratchDir(const std::string& name);

// Debian opencv-doc's sample data (vtest.avi, chessboards, ...).
std::filesystem::path opencvSampleDir();

std::filesystem::path sourceDir();
std::filesystem::path binaryDir();
std::filesystem::path laparBinary();

struct CommandResult {
  int exit_code = -1;   // the process's exit status; 128 + N when killed by signal N
  std::string output;   // stdout and stderr together
};

// Runs argv (no shell) with a timeout; kills the process group when it runs over.
CommandResult runCommand(const std::vector<std::string>& argv, double timeout_s = 300.0);

// runCommand of the lapar binary with `args` after it.
CommandResult runLapar(std::vector<std::string> args, double timeout_s = 300.0);

// Like runCommand, but sends `signal` to the process once its output contains `marker`
// (e.g. a progress line), as a user pressing Ctrl-C would.
CommandResult runCommandAndSignal(const std::vector<std::string>& argv, const std::string& marker,
                                  int signal, double timeout_s = 300.0);

// The message of the lapar::Error that `f` throws, or "(no error)".
std::string errorOf(const std::function<void()>& f);

// Whole files, and simple CSV (no quoting; a trailing comma is an empty last cell).
std::string readText(const std::filesystem::path& path);
void writeText(const std::filesystem::path& path, const std::string& text);  // makes folders
std::vector<std::vector<std::string>> readCsv(const std::filesystem::path& path);

}  // namespace lapar::test
