// lapar: augmented-reality overlays for laparoscopic training video.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <map>
#include <string>

#include "app/cli/commands.h"
#include "media/error.h"
#include "media/media_log.h"

int main(int argc, char** argv) {
  CLI::App app{"lapar: augmented-reality overlays for laparoscopic surgical training"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "lapar 0.1.0");
  bool verbose = false;
  app.add_flag("--verbose", verbose, "Show FFmpeg's and the encoders' own messages");
  std::map<std::string, lapar::CommandRunner> runners;
  runners["author"] = lapar::addAuthorCommand(app);
  runners["calibrate"] = lapar::addCalibrateCommand(app);
  runners["info"] = lapar::addInfoCommand(app);
  runners["lesson"] = lapar::addLessonCommand(app);
  runners["metrics"] = lapar::addMetricsCommand(app);
  runners["play"] = lapar::addPlayCommand(app);
  runners["render"] = lapar::addRenderCommand(app);
  runners["synth"] = lapar::addSynthCommand(app);
  runners["track"] = lapar::addTrackCommand(app);
  runners["train-detector"] = lapar::addTrainDetectorCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  // FFmpeg's own per-packet messages only with --verbose: lapar reports damage itself.
  lapar::setMediaLogLevel(verbose ? lapar::MediaLogLevel::kInfo : lapar::MediaLogLevel::kQuiet);
  try {
    for (auto* sub : app.get_subcommands()) return runners.at(sub->get_name())();
  } catch (const lapar::UsageError& e) {
    std::fprintf(stderr, "lapar: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lapar: error: %s\n", e.what());
    return 1;
  }
  return 2;
}
