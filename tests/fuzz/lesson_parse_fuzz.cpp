// libFuzzer target: any bytes as lesson.json -> parseLesson, in a fixed lesson folder whose media
// are empty files that a fake probe accepts (so paths resolve and the validator runs to the end
// without FFmpeg). Besides crashes and sanitizer reports, it checks the loader's contract: a
// lesson or problems, never both, and every problem with a message and a JSON Pointer.
//
//   lapar_lesson_parse_fuzz -max_total_time=30 -dict=tests/fuzz/lesson.dict CORPUS SEEDS...
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "lesson/format/lesson_loader.h"

namespace {

namespace fs = std::filesystem;

class AcceptingProbe final : public lapar::MediaProbe {
 public:
  lapar::MediaInfo probe(const fs::path&, lapar::MediaKind kind) const override {
    return {{640, 360}, kind == lapar::MediaKind::kVideo ? 4'000'000 : -1};
  }
};

// The media names of tests/lesson/data/example, a bands file and a link out of the folder.
class Folder {
 public:
  Folder() {
    char pattern[] = "/tmp/lapar-lesson-fuzz-XXXXXX";
    if (!mkdtemp(pattern)) std::abort();
    dir_ = fs::canonical(pattern);
    for (const char* file : {"reference.png", "clips/demo.mp4", "images/scissors.png",
                             "models/scissors.glb", "models/tips.xml"}) {
      fs::create_directories((dir_ / file).parent_path());
      std::ofstream(dir_ / file) << "";
    }
    std::ofstream(dir_ / "bands.json")
        << R"({"units": "px", "metrics": {"path_length": {"good": [0, 3000]}},
              "steps": {"cut": {"idle_time_pct": {"good": [null, 20]}}}})";
    fs::create_symlink("/etc/hostname", dir_ / "out.png");
  }
  ~Folder() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  const fs::path& dir() const { return dir_; }

 private:
  fs::path dir_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const Folder folder;
  static const AcceptingProbe probe;
  const std::string text(reinterpret_cast<const char*>(data), size);
  const lapar::LessonLoadResult r = lapar::parseLesson(text, folder.dir(), probe);
  if (r.ok() == !r.problems.empty()) __builtin_trap();
  for (const lapar::LessonProblem& p : r.problems) {
    if (p.file.empty() || p.message.empty()) __builtin_trap();
    if (!p.json_path.empty() && p.json_path[0] != '/') __builtin_trap();
    if (p.toString().empty()) __builtin_trap();
  }
  if (r.ok() && r.lesson->steps.empty()) __builtin_trap();
  return 0;
}
