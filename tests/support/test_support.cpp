#include "tests/support/test_support.h"

#include "media/error.h"
#include "media/media_log.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace lapar::test {

std::filesystem::path sourceDir() { return LAPAR_SOURCE_DIR; }
std::filesystem::path binaryDir() { return LAPAR_BINARY_DIR; }
std::filesystem::path laparBinary() { return binaryDir() / "lapar"; }
std::filesystem::path opencvSampleDir() { return "/usr/share/doc/opencv-doc/examples/data"; }

std::filesystem::path scratchDir(const std::string& name) {
  const auto dir = binaryDir() / "test-scratch" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::filesystem::path suiteScratchDir(const std::string& name) {
  return scratchDir(name + "." + std::to_string(getpid()));
}

CommandResult runCommand(const std::vector<std::string>& argv, double timeout_s) {
  return runCommandAndSignal(argv, "", 0, timeout_s);
}

CommandResult runCommandAndSignal(const std::vector<std::string>& argv, const std::string& marker,
                                  int signal_number, double timeout_s) {
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) throw std::runtime_error("pipe() failed");
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork() failed");
  if (pid == 0) {
    setpgid(0, 0);
    dup2(pipe_fds[1], STDOUT_FILENO);
    dup2(pipe_fds[1], STDERR_FILENO);
    close(pipe_fds[0]);
    close(pipe_fds[1]);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    _exit(127);
  }
  close(pipe_fds[1]);
  fcntl(pipe_fds[0], F_SETFL, O_NONBLOCK);
  CommandResult result;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  bool exited = false, signalled = false;
  char buffer[4096];
  while (true) {
    ssize_t n;
    while ((n = read(pipe_fds[0], buffer, sizeof(buffer))) > 0) result.output.append(buffer, n);
    if (signal_number != 0 && !signalled && !exited &&
        result.output.find(marker) != std::string::npos) {
      kill(pid, signal_number);
      signalled = true;
    }
    if (!exited && waitpid(pid, &status, WNOHANG) == pid) exited = true;
    if (exited && n <= 0) break;
    if (!exited && std::chrono::steady_clock::now() > deadline) {
      kill(-pid, SIGKILL);
      waitpid(pid, &status, 0);
      exited = true;
      result.output += "\n[runCommand: killed after timeout]\n";
    }
    if (n <= 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  close(pipe_fds[0]);
  if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  else if (WIFSIGNALED(status)) result.exit_code = 128 + WTERMSIG(status);
  return result;
}

CommandResult runLapar(std::vector<std::string> args, double timeout_s) {
  args.insert(args.begin(), laparBinary().string());
  return runCommand(args, timeout_s);
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

std::string readText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void writeText(const std::filesystem::path& path, const std::string& text) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

std::vector<std::vector<std::string>> readCsv(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    rows.push_back(cells);
  }
  return rows;
}

}  // namespace lapar::test

namespace {
// Tests print only FFmpeg's errors, not every encoder's statistics.
[[maybe_unused]] const bool kQuietFfmpeg =
    (lapar::setMediaLogLevel(lapar::MediaLogLevel::kError), true);
}  // namespace
