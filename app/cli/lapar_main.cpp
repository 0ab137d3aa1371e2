// The `lapar` command line: the subcommands registered on one CLI11 app, parsed and run.
#include "app/cli/commands.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <map>
#include <string>

#include "media/error.h"
#include "media/media_log.h"

namespace lapar {

int runLapar(int argc, char** argv) {
  CLI::App app{"lapar: augmented-reality overlays for laparoscopic surgical training"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "lapar 0.1.0");
  bool verbose = false;
  app.add_flag("--verbose", verbose, "Show FFmpeg's and the encoders' own messages");
  std::map<std::string, CommandRunner> runners;
  runners["author"] = addAuthorCommand(app);
  runners["calibrate"] = addCalibrateCommand(app);
  runners["info"] = addInfoCommand(app);
  runners["lesson"] = addLessonCommand(app);
  runners["metrics"] = addMetricsCommand(app);
  runners["play"] = addPlayCommand(app);
  runners["render"] = addRenderCommand(app);
  runners["synth"] = addSynthCommand(app);
  runners["track"] = addTrackCommand(app);
  runners["train-detector"] = addTrainDetectorCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  // FFmpeg's own per-packet messages only with --verbose: lapar reports damage itself.
  setMediaLogLevel(verbose ? MediaLogLevel::kInfo : MediaLogLevel::kQuiet);
  try {
    for (auto* sub : app.get_subcommands()) return runners.at(sub->get_name())();
  } catch (const UsageError& e) {
    std::fprintf(stderr, "lapar: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lapar: error: %s\n", e.what());
    return 1;
  }
  return 2;
}

}  // namespace lapar
