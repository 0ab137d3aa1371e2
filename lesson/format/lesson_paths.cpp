#include "lesson/format/lesson_paths.h"

#include <algorithm>
#include <system_error>

#include "media/message_text.h"

namespace lapar {
namespace {

namespace fs = std::filesystem;

ResolvedPath failure(std::string error) { return {{}, std::move(error)}; }

}  // namespace

bool isInside(const fs::path& path, const fs::path& dir) {
  auto p = path.begin();
  for (auto d = dir.begin(); d != dir.end(); ++d, ++p) {
    if (d->empty()) continue;  // a trailing separator
    if (p == path.end() || *p != *d) return false;
  }
  return true;
}

ResolvedPath resolveLessonPath(const fs::path& dir, const std::string& src) {
  if (src.empty()) return failure("must name a file in the lesson folder, not \"\"");
  if (src.find('\0') != std::string::npos) return failure("must not contain a NUL character");
  const fs::path relative(src);
  if (relative.is_absolute() || relative.has_root_name() || relative.has_root_directory())
    return failure(inQuotes(src) +
                   " is an absolute path; media paths are relative to the lesson "
                   "folder");
  const fs::path joined = (dir / relative).lexically_normal();
  if (!isInside(joined, dir)) return failure(inQuotes(src) + " leaves the lesson folder");
  std::error_code ec;
  const fs::path real = fs::weakly_canonical(joined, ec);
  if (ec) return failure(inQuotes(src) + " cannot be resolved: " + ec.message());
  if (!isInside(real, dir))
    return failure(inQuotes(src) + " leaves the lesson folder through a symbolic link (to " +
                   real.string() + ")");
  const fs::file_status status = fs::status(real, ec);
  if (ec || !fs::exists(status)) {
    // weakly_canonical keeps a dangling link as it is: say where it points when that is out.
    if (fs::is_symlink(fs::symlink_status(real, ec))) {
      fs::path target = fs::read_symlink(real, ec);
      if (!ec && target.is_relative()) target = real.parent_path() / target;
      if (!ec && !isInside(target.lexically_normal(), dir))
        return failure(inQuotes(src) + " leaves the lesson folder through a symbolic link (to " +
                       target.lexically_normal().string() + ")");
    }
    return failure("file " + inQuotes(src) + " does not exist");
  }
  if (fs::is_directory(status)) return failure(inQuotes(src) + " is a folder, not a file");
  if (!fs::is_regular_file(status)) return failure(inQuotes(src) + " is not a regular file");
  return {real, ""};
}

}  // namespace lapar
