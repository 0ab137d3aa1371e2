// saveLessonFile: temporary file, fsync, backup by hard link, rename over, fsync the folder.
// POSIX calls throughout: std::filesystem cannot fsync.
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "lesson/format/lesson_loader.h"
#include "lesson/format/lesson_writer.h"
#include "media/error.h"

namespace lapar {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail(const std::string& what, const fs::path& path) {
  throw Error("cannot save the lesson: " + what + " " + path.string() + " (" +
              std::strerror(errno) + ")");
}

class Fd {
 public:
  Fd(const fs::path& path, int flags, mode_t mode = 0644)
      : fd_(::open(path.c_str(), flags | O_CLOEXEC, mode)) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  // Closes now, so that an error closing (NFS reports write errors there) is seen.
  bool close() {
    const int fd = fd_;
    fd_ = -1;
    return ::close(fd) == 0;
  }

 private:
  int fd_;
};

void writeAll(int fd, const char* data, size_t size, const fs::path& path) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) fail("cannot write", path);
    data += n;
    size -= static_cast<size_t>(n);
  }
}

void writeSynced(const fs::path& path, const std::string& text, const SaveHook& hook) {
  Fd fd(path, O_WRONLY | O_CREAT | O_TRUNC);
  if (fd.get() < 0) fail("cannot create", path);
  const size_t half = text.size() / 2;
  writeAll(fd.get(), text.data(), half, path);
  if (hook) hook(SaveStage::kTempHalfWritten);
  writeAll(fd.get(), text.data() + half, text.size() - half, path);
  if (::fsync(fd.get()) != 0) fail("cannot sync", path);
  if (!fd.close()) fail("cannot close", path);
}

void copySynced(const fs::path& from, const fs::path& to) {
  Fd in(from, O_RDONLY);
  if (in.get() < 0) fail("cannot read", from);
  std::string text;
  char buffer[65536];
  for (ssize_t n; (n = ::read(in.get(), buffer, sizeof(buffer))) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) fail("cannot read", from);
    text.append(buffer, static_cast<size_t>(n));
  }
  writeSynced(to, text, {});
}

void renameOver(const fs::path& from, const fs::path& to) {
  if (::rename(from.c_str(), to.c_str()) != 0) fail("cannot rename " + from.string() + " to", to);
}

void syncFolder(const fs::path& dir) {
  Fd fd(dir, O_RDONLY | O_DIRECTORY);
  if (fd.get() < 0 || ::fsync(fd.get()) != 0) fail("cannot sync the folder", dir);
}

// lesson.json.bak becomes the previous lesson.json in one rename: a crash never leaves a
// half-written backup either.
void keepBackup(const fs::path& dir) {
  const fs::path current = dir / kLessonFileName, staged = dir / "lesson.json.bak.tmp";
  ::unlink(staged.c_str());
  if (::link(current.c_str(), staged.c_str()) != 0) {
    if (errno == ENOENT) return;  // a new lesson: nothing to keep
    copySynced(current, staged);  // file systems without hard links (FAT, some shares)
  }
  renameOver(staged, dir / kLessonBackupName);
}

}  // namespace

void saveLessonFile(const fs::path& dir, const std::string& text, const SaveHook& hook) {
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) fail("no folder", dir);
  const fs::path temp = dir / kLessonTempName;
  writeSynced(temp, text, hook);
  if (hook) hook(SaveStage::kTempSynced);
  keepBackup(dir);
  if (hook) hook(SaveStage::kBackupKept);
  renameOver(temp, dir / kLessonFileName);
  if (hook) hook(SaveStage::kReplaced);
  syncFolder(dir);
}

}  // namespace lapar
