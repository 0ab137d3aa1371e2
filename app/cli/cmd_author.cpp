// `lapar author [--lesson DIR] (--input VIDEO | --camera /dev/videoN)`: the instructor's lesson
// editor (app/editor/author_view.h, docs/EDITOR.md). A folder without lesson.json starts a new lesson
// whose reference frame is the video's first frame (written as reference.png).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "app/cli/commands.h"
#include "app/editor/author_video.h"
#include "app/editor/author_view.h"
#include "lesson/format/lesson_document.h"
#include "media/error.h"
#include "media/ffmpeg/image_io.h"
#include "render/gl/glfw_window.h"

namespace lapar {
namespace {

namespace fs = std::filesystem;

struct AuthorArgs {
  std::string lesson = ".";
  std::string input, camera;
  std::string screenshots, ui_map;
};

LessonDocument openOrCreate(const fs::path& dir, const AuthorVideo& video) {
  if (fs::exists(dir / kLessonFileName)) return LessonDocument::open(dir, defaultMediaProbe());
  fs::create_directories(dir);
  const char* src = "reference.png";
  if (!fs::exists(dir / src)) writePng(dir / src, video.frame().image);
  const cv::Mat reference = readImage(dir / src);
  std::fprintf(stderr, "author: new lesson in %s on %s (%dx%d)\n", dir.c_str(), src,
               reference.cols, reference.rows);
  return LessonDocument::create(dir, src, reference.size(), defaultMediaProbe());
}

int runAuthor(const AuthorArgs& args) {
  if (args.input.empty() == args.camera.empty())
    throw UsageError("author: give exactly one of --input VIDEO and --camera /dev/videoN");
  const bool camera = !args.camera.empty();
  AuthorVideo video(camera ? args.camera : args.input, camera);
  LessonDocument document = openOrCreate(args.lesson, video);
  WindowOptions wo;
  wo.title = "lapar author: " + fs::absolute(args.lesson).lexically_normal().string();
  wo.width = 1600;
  wo.height = 900;
  auto window = GlfwWindow::open(wo);
  AuthorOptions options;
  options.screenshot_dir = args.screenshots;
  options.ui_map = args.ui_map;
  AuthorView view(*window, std::move(document), video, options);
  view.run();
  return 0;
}

}  // namespace

CommandRunner addAuthorCommand(CLI::App& app) {
  auto args = std::make_shared<AuthorArgs>();
  CLI::App* cmd = app.add_subcommand(
      "author", "The lesson editor: anchors, overlays, steps and triggers over a video or camera");
  cmd->add_option("--lesson", args->lesson,
                  "The lesson folder (made, with a new lesson, when it has no lesson.json)");
  cmd->add_option("--input", args->input, "A video to author on (play, pause, scrub)");
  cmd->add_option("--camera", args->camera, "A V4L2 camera (/dev/videoN) to author on, live");
  cmd->add_option("--screenshot-dir", args->screenshots,
                  "Where F12 writes screenshots of the editor (default: the lesson folder)");
  // Scripted UI tests: widget rectangles and the editor's state as JSON, every change.
  cmd->add_option("--ui-map", args->ui_map)->group("");
  return [cmd, args] { return cmd->parsed() ? runAuthor(*args) : 2; };
}

}  // namespace lapar
