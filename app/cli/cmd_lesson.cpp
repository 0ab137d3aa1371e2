// `lapar lesson check DIR`: validates a lesson folder (lesson.json and every medium it uses)
// without playing it. Prints "ok: <title>, N steps, M anchors, K media files", or every problem,
// one per line, and exits 1.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>

#include "app/cli/commands.h"
#include "lesson/format/lesson_loader.h"
#include "media/media_log.h"

namespace lapar {
namespace {

std::string plural(size_t n, const char* word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

int runCheck(const std::string& dir) {
  const LessonLoadResult r = loadLesson(dir);
  if (!r.ok()) {
    for (const LessonProblem& p : r.problems) std::fprintf(stderr, "%s\n", p.toString().c_str());
    std::fprintf(stderr, "lapar: %s: %s\n", dir.c_str(),
                 plural(r.problems.size(), "problem").c_str());
    return 1;
  }
  const Lesson& l = *r.lesson;
  std::printf("ok: %s, %s, %s, %s\n", l.title.c_str(), plural(l.steps.size(), "step").c_str(),
              plural(l.anchors.size(), "anchor").c_str(),
              plural(l.mediaFiles().size(), "media file").c_str());
  return 0;
}

}  // namespace

CommandRunner addLessonCommand(CLI::App& app) {
  CLI::App* lesson = app.add_subcommand("lesson", "Work with lesson folders (docs/LESSONS.md)");
  lesson->require_subcommand(1);
  CLI::App* check = lesson->add_subcommand(
      "check",
      "Validate a lesson folder: lesson.json and every medium it uses; lists every "
      "problem (exit 1) or prints a summary");
  auto dir = std::make_shared<std::string>();
  check->add_option("DIR", *dir, "The lesson folder (holding lesson.json)")->required();
  return [&app, check, dir] {
    // The problems say why a medium does not decode; FFmpeg's own lines would only repeat it.
    if (app.count("--verbose") == 0) setMediaLogLevel(MediaLogLevel::kQuiet);
    return check->parsed() ? runCheck(*dir) : 2;
  };
}

}  // namespace lapar
