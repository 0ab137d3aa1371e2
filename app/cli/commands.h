#pragma once
// Each `lapar` subcommand registers its options on the CLI11 app and returns the function that
// runs it. Exit codes: 0 ok, 1 runtime error, 2 usage error.

#include <functional>

namespace CLI {
class App;
}

namespace lapar {

using CommandRunner = std::function<int()>;

// The whole `lapar` command: parses argv, runs the subcommand, returns the exit code.
int runLapar(int argc, char** argv);

CommandRunner addAuthorCommand(CLI::App& app);
CommandRunner addCalibrateCommand(CLI::App& app);
// `calibrate marker`, under `calibrate`: runs it and returns its exit code, or -1 when not given.
CommandRunner addCalibrateMarkerCommand(CLI::App& calibrate);
CommandRunner addInfoCommand(CLI::App& app);
CommandRunner addLessonCommand(CLI::App& app);
CommandRunner addMetricsCommand(CLI::App& app);
CommandRunner addPlayCommand(CLI::App& app);
CommandRunner addRenderCommand(CLI::App& app);
CommandRunner addSynthCommand(CLI::App& app);
CommandRunner addTrackCommand(CLI::App& app);
CommandRunner addTrainDetectorCommand(CLI::App& app);

}  // namespace lapar
