// `lapar calibrate`: camera intrinsics (one camera) or a stereo pair (--right) from chessboard
// images, written as OpenCV FileStorage YAML for `lapar track` and the 3D overlays. Images are
// read through FFmpeg (the lapar binary has no OpenCV imgcodecs).
#include <CLI/CLI.hpp>

#include <glob.h>

#include <cstdio>

#include "app/cli/commands.h"
#include "media/error.h"
#include "tracking/stereo/calibration.h"

namespace lapar {
namespace {

struct CalibrateArgs {
  std::string images, right, board, output;
  double square_mm = 0;
};

// The shell may leave a pattern quoted ('left*.jpg'): expand it here, sorted by name.
std::vector<std::filesystem::path> expand(const std::string& option, const std::string& pattern) {
  glob_t g{};
  const int rc = ::glob(pattern.c_str(), 0, nullptr, &g);
  std::vector<std::filesystem::path> out;
  for (size_t i = 0; rc == 0 && i < g.gl_pathc; ++i) out.emplace_back(g.gl_pathv[i]);
  globfree(&g);
  if (out.empty()) throw UsageError(option + " '" + pattern + "': matches no file");
  return out;
}

// "9x6": inner corners per row x per column (odd counts are normal, so not parseSize).
cv::Size parseBoard(const std::string& text) {
  int w = 0, h = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < 2 || h < 2 || w > 100 ||
      h > 100)
    throw UsageError("--board '" + text +
                     "': expected inner corners per row x per column, e.g. 9x6 (a board of "
                     "10x7 squares)");
  return {w, h};
}

void printDetection(const BoardDetection& found, size_t images, bool pairs) {
  std::fprintf(stderr, "board found in %zu of %zu %s\n", found.left.size(), images,
               pairs ? "pairs" : "images");
  for (const auto& s : found.skipped) std::fprintf(stderr, "skipped: %s\n", s.c_str());
}

void printCamera(const char* name, const MonoCalibration& c) {
  const cv::Matx33d& k = c.camera.camera_matrix;
  std::printf("%s: %d views, RMS %.3f px, fx %.2f fy %.2f cx %.2f cy %.2f (%dx%d)\n", name,
              c.views, c.rms_px, k(0, 0), k(1, 1), k(0, 2), k(1, 2), c.camera.width,
              c.camera.height);
}

int runCalibrate(const CalibrateArgs& args) {
  // Not CLI11-required: `calibrate marker` has options of its own.
  if (args.images.empty()) throw UsageError("--images is required (or `lapar calibrate marker`)");
  if (args.output.empty()) throw UsageError("--output is required");
  const ChessboardSpec board{parseBoard(args.board), args.square_mm};
  if (!(board.square_mm > 0)) throw UsageError("--square-mm: expected a size above 0 mm");
  const auto left = expand("--images", args.images);
  if (args.right.empty()) {
    const BoardDetection found = detectChessboards(left, board.inner_corners);
    printDetection(found, left.size(), false);
    const MonoCalibration calib = calibrateMono(found, board);
    printCamera("camera", calib);
    writeMonoCalibration(args.output, calib, board);
  } else {
    const auto right = expand("--right", args.right);
    const BoardDetection found = detectChessboardPairs(left, right, board.inner_corners);
    printDetection(found, left.size(), true);
    const StereoCalibration calib = calibrateStereo(found, board);
    printCamera("left", calib.left);
    printCamera("right", calib.right);
    const cv::Vec3d& t = calib.rig.T;
    std::printf("stereo: RMS %.3f px, baseline %.2f mm, T [%.2f %.2f %.2f] mm\n", calib.rms_px,
                calib.rig.baselineMm(), t[0], t[1], t[2]);
    writeStereoCalibration(args.output, calib, board);
  }
  std::fprintf(stderr, "wrote %s\n", args.output.c_str());
  return 0;
}

}  // namespace

CommandRunner addCalibrateCommand(CLI::App& app) {
  auto args = std::make_shared<CalibrateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate", "Camera or stereo-pair calibration from chessboard images (OpenCV YAML out)");
  cmd->add_option("--images", args->images,
                  "Chessboard images (left camera for a pair): a file pattern such as "
                  "'left*.jpg', taken in name order (required)");
  cmd->add_option("--right", args->right,
                  "The right camera's images, paired with --images in name order: calibrates "
                  "the stereo pair (M1 D1 M2 D2 R T E F R1 R2 P1 P2 Q)");
  cmd->add_option("--board", args->board,
                  "Inner corners per row x per column, e.g. 9x6 (required)");
  cmd->add_option("--square-mm", args->square_mm, "Side of one square in mm (required)");
  cmd->add_option("--output,-o", args->output, "Calibration file (.yml, or .xml) (required)");
  const CommandRunner marker = addCalibrateMarkerCommand(*cmd);
  return [args, marker] {
    const int rc = marker();
    return rc >= 0 ? rc : runCalibrate(*args);
  };
}

}  // namespace lapar
