// `lapar metrics`: motion metrics of a training run from tip tracks (lapar's tips CSV or the
// generic t_s,tool,x,y[,z]), per tool, hand and step, as JSON, CSV and a self-contained HTML
// report with PNG versions of its plots.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>

#include "app/cli/cli_util.h"
#include "app/cli/commands.h"
#include "app/report/metrics_output.h"
#include "app/report/metrics_plot.h"
#include "app/report/metrics_report.h"
#include "lesson/player/reference_bands.h"
#include "media/error.h"
#include "media/ffmpeg/image_io.h"
#include "tracking/motion/motion_analyzer.h"
#include "tracking/motion/motion_tracks.h"

namespace lapar {
namespace {

namespace fs = std::filesystem;

struct MetricsArgs {
  std::string tracks, units, steps, dominant = "right", hands = "left,right";
  std::string json, csv, report, png_dir, bands, image_size;
  std::vector<std::string> trocars;
  double idle_speed = -1, q = 0.1, r = 0.49, window_s = 0.2, gap_s = 0.25;
};

// An image size for the pixel idle threshold when none was given: said out loud, never hidden.
const cv::Size kAssumedImageSize(1920, 1080);

MotionSettings settingsOf(const MetricsArgs& args, LengthUnit unit) {
  MotionSettings s;
  if (!(args.q > 0) || !(args.r > 0)) throw UsageError("--q and --r must be positive");
  if (!(args.window_s > 0)) throw UsageError("--window must be a positive number of seconds");
  if (!(args.gap_s > 0)) throw UsageError("--gap must be a positive number of seconds");
  s.process_noise_q = args.q;
  s.measurement_noise_r = args.r;
  s.derivative_window_s = args.window_s;
  s.gap_s = args.gap_s;
  if (args.idle_speed >= 0) s.idle_speed = args.idle_speed;
  if (!args.image_size.empty()) {
    s.image_size = parseSize("--image-size", args.image_size);
  } else if (unit == LengthUnit::kPixel && !s.idle_speed) {
    s.image_size = kAssumedImageSize;
    std::fprintf(stderr,
                 "lapar: warning: pixel tracks without --image-size: the idle threshold assumes "
                 "a 1920x1080 image (0.5 %% of its diagonal per second)\n");
  }
  for (const std::string& t : args.trocars) {
    const size_t eq = t.find('=');
    if (eq == std::string::npos || eq == 0)
      throw UsageError("--trocar '" + t + "': expected TOOL=x,y,z");
    const auto v = parseNumbers("--trocar", t.substr(eq + 1), 3, 3);
    s.trocar[t.substr(0, eq)] = {v[0], v[1], v[2]};
  }
  return s;
}

HandAssignment handsOf(const MetricsArgs& args) {
  HandAssignment hands;
  const size_t comma = args.hands.find(',');
  if (comma == std::string::npos || comma == 0 || comma + 1 == args.hands.size())
    throw UsageError("--hands '" + args.hands + "': expected LEFT_TOOL,RIGHT_TOOL");
  hands.left = args.hands.substr(0, comma);
  hands.right = args.hands.substr(comma + 1);
  if (args.dominant != "left" && args.dominant != "right")
    throw UsageError("--dominant '" + args.dominant + "': expected left or right");
  hands.right_dominant = args.dominant == "right";
  return hands;
}

std::vector<std::string> writePngs(const RunMetrics& run, const fs::path& dir,
                                   const std::string& stem) {
  fs::create_directories(dir);
  std::vector<PlotFigure> figures = speedFigures(run);
  figures.push_back(pathFigure(run));
  figures.push_back(trajectoryFigure(run));
  std::vector<std::string> names;
  for (const PlotFigure& f : figures) {
    const fs::path path = dir / (stem + "_" + f.title + ".png");
    writePng(path, toImage(f));
    names.push_back(path.string());
  }
  return names;
}

void printSummary(const RunMetrics& run) {
  const std::string u = toString(run.unit);
  std::printf("%-12s %10s %12s %10s %8s %8s\n", "tool", "time_s", ("path_" + u).c_str(),
              ("speed_" + u + "/s").c_str(), "idle_%", "unseen_%");
  for (const auto& [id, m] : run.task.tools) {
    const auto v = [&](Metric metric) { return m[metric].value_or(NAN); };
    std::printf("%-12s %10.2f %12.1f %10.2f %8.1f %8.1f\n", id.c_str(), v(Metric::kTime),
                v(Metric::kPathLength), v(Metric::kMeanSpeed), v(Metric::kIdleTimePct),
                v(Metric::kOutOfViewPct));
    if (!m.note.empty()) std::fprintf(stderr, "lapar: warning: %s: %s\n", id.c_str(), m.note.c_str());
  }
  if (run.task.bimanual_dexterity)
    std::printf("bimanual dexterity %.3f\n", *run.task.bimanual_dexterity);
}

int runMetrics(const MetricsArgs& args) {
  if (args.json.empty() && args.csv.empty() && args.report.empty())
    throw UsageError("metrics: give at least one of --json, --csv, --report");
  const InputUnits units = args.units.empty() ? InputUnits::kAuto : parseInputUnits(args.units);
  const HandAssignment hands = handsOf(args);
  const TrackSet tracks = readTracksCsv(args.tracks, units);
  const std::vector<StepSpan> steps =
      args.steps.empty() ? std::vector<StepSpan>{} : readStepsCsv(args.steps);
  std::optional<ReferenceBands> bands;
  if (!args.bands.empty()) {
    bands = readReferenceBands(args.bands);
    if (bands->unit && *bands->unit != tracks.unit)
      throw UsageError(args.bands + ": its bands are in " + toString(*bands->unit) +
                       " but the tracks are in " + toString(tracks.unit));
  }
  const RunMetrics run = analyzeRun(tracks, steps, settingsOf(args, tracks.unit), hands);
  if (!run.hasMotion()) {
    std::string why;
    for (const auto& [id, m] : run.task.tools) why += "; " + id + ": " + m.note;
    throw Error(args.tracks + ": not enough data for motion metrics (no tool has " +
                std::to_string(kMinDerivativeSamples) + " visible samples in a row)" + why);
  }
  if (!args.json.empty()) writeTextFile(args.json, metricsJson(run, args.tracks).dump(2) + "\n");
  if (!args.csv.empty()) writeTextFile(args.csv, metricsCsv(run));
  if (!args.report.empty()) {
    const fs::path report(args.report);
    const fs::path png_dir = args.png_dir.empty()
                                 ? report.parent_path() / (report.stem().string() + "_plots")
                                 : fs::path(args.png_dir);
    const auto pngs = writePngs(run, png_dir.empty() ? "." : png_dir, report.stem().string());
    writeTextFile(report, metricsReportHtml(run, args.tracks, bands ? &*bands : nullptr, pngs));
  }
  printSummary(run);
  return 0;
}

}  // namespace

CommandRunner addMetricsCommand(CLI::App& app) {
  auto args = std::make_shared<MetricsArgs>();
  CLI::App* cmd = app.add_subcommand(
      "metrics", "Motion metrics of a training run (JSON, CSV, HTML report) from tip tracks");
  cmd->add_option("--tracks", args->tracks,
                  "Tip tracks: lapar's tips CSV or the generic t_s,tool,x,y[,z]")
      ->required();
  cmd->add_option("--units", args->units,
                  "Length unit of the generic CSV: mm, px or m (m is reported in mm); for "
                  "lapar's CSV, px or mm forces those columns");
  cmd->add_option("--steps", args->steps, "Lesson steps: CSV step,t_start_s,t_end_s");
  cmd->add_option("--dominant", args->dominant, "Dominant hand: left or right (default right)");
  cmd->add_option("--hands", args->hands, "Tool ids of the left and right hands (default left,right)");
  cmd->add_option("--json", args->json, "Write the metrics as JSON");
  cmd->add_option("--csv", args->csv, "Write the metrics as CSV (one row per scope and tool)");
  cmd->add_option("--report", args->report, "Write the self-contained HTML report");
  cmd->add_option("--png-dir", args->png_dir,
                  "Folder for the plots as PNG (default: <report>_plots beside the report)");
  cmd->add_option("--reference-bands", args->bands, "Reference bands (bands.json) to compare with");
  cmd->add_option("--image-size", args->image_size,
                  "WxH of the video, for the pixel idle threshold (0.5 % of the diagonal per s)");
  cmd->add_option("--idle-speed", args->idle_speed,
                  "Idle below this speed (unit/s; default 5 mm/s or 0.5 % of the diagonal/s)");
  cmd->add_option("--q", args->q, "Kalman process noise per 40 ms (default 0.1)");
  cmd->add_option("--r", args->r, "Kalman measurement noise, unit^2 (default 0.49)");
  cmd->add_option("--window", args->window_s, "Derivative window in seconds (default 0.2)");
  cmd->add_option("--gap", args->gap_s, "Longer intervals are gaps, not seen (default 0.25 s)");
  cmd->add_option("--trocar", args->trocars, "TOOL=x,y,z insertion point for depth (3D, mm)");
  return [args] { return runMetrics(*args); };
}

}  // namespace lapar
