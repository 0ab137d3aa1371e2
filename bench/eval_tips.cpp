// eval_tips: accuracy and speed of the instrument-tip detectors and of the full tracker, as in
// the thesis's table 22: RMSE in x and y, TPR and PPV with a true positive within the thesis's
// radius sqrt(RMSEx² + RMSEy²) and within 10 / 20 / 30 px, identity switches, time per frame.
//
//   eval_tips --video V --truth truth.csv   [--detector D] [--frames A:B] [--name N] [--csv F]
//   eval_tips --video V --labels labels.csv [--detector D] [--frames A:B] ...
//   eval_tips --timing --video V [--detector D] [--frames N]   (384x288, 1280x720, 1920x1080)
//   any of them: [--json F [--commit HASH]] also writes the rows and a run header as JSON
//
// --truth is `lapar synth --truth` (exact tips, per tool id); --labels the training-label CSV
// (frame,tool,x_px,y_px; tool numbers need not be stable identities, so identity switches are
// only counted against --truth). Predictions: the detector's best candidates (at most as many
// as there are tools), and the tracker's visible and occluded tips. Each frame's predictions
// are matched to the truths by the assignment with the smallest summed distance.
#include <CLI/CLI.hpp>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <functional>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "bench/run_info.h"
#include "media/error.h"
#include "media/ffmpeg/image_io.h"
#include "media/frame_source.h"
#include "tracking/tools/tip_labels.h"
#include "tracking/tools/tool_detector.h"
#include "tracking/tools/tool_tracker.h"

namespace lapar {
namespace {

struct Args {
  std::string video, truth, labels, detector = "shaft", frames, name, csv, dump, show;
  std::string json, commit;
  double show_min_px = 3;
  int tools = 2;
  double min_score = -1;  // < 0: the tracker's default
  double max_carried_speed = -1;  // mm/s; < 0: the tracker's default
  double max_occluded_s = -1;  // < 0: the tracker's default
  int reacquire = -1;     // < 0: the tracker's default
  double kalman_r = -1, kalman_q = -1;  // mm²; < 0: the tracker's default
  bool timing = false;
  int timing_frames = 60;
};

struct Truth {
  std::string tool;
  cv::Point2d p;
};
using FrameTruths = std::map<int64_t, std::vector<Truth>>;

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(item);
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

// lapar synth's truth.csv: <tool>_x_px, <tool>_y_px, <tool>_visible per tool.
FrameTruths readSynthTruth(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open the truth file");
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = splitCsv(line);
  std::vector<std::pair<std::string, size_t>> tools;
  for (size_t i = 0; i < header.size(); ++i) {
    const std::string& h = header[i];
    if (h.size() > 5 && h.substr(h.size() - 5) == "_x_px") tools.push_back({h.substr(0, h.size() - 5), i});
  }
  if (tools.empty()) throw Error(path + ": no <tool>_x_px columns; expected lapar synth's truth");
  FrameTruths truths;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = splitCsv(line);
    const int64_t frame = std::stoll(f[0]);
    auto& list = truths[frame];
    for (const auto& [tool, col] : tools)
      if (col + 2 < f.size() && f[col + 2] == "1")
        list.push_back({tool, {std::stod(f[col]), std::stod(f[col + 1])}});
  }
  return truths;
}

FrameTruths fromLabels(const TipLabels& labels) {
  FrameTruths truths;
  for (const auto& [frame, list] : labels.frames)
    for (const TipLabel& l : list) truths[frame].push_back({l.tool, l.tip_px});
  return truths;
}

struct Prediction {
  std::string tool;  // the track's id; empty for raw detections
  cv::Point2d p;
};

struct Pair {
  size_t truth, prediction;
  double d;
};

// The assignment of predictions to truths with the smallest summed distance (few objects).
std::vector<Pair> match(const std::vector<Truth>& truths, const std::vector<Prediction>& preds) {
  std::vector<Pair> best, current;
  double best_sum = 1e300;
  std::vector<char> used(preds.size(), 0);
  const size_t pairs = std::min(truths.size(), preds.size());
  std::function<void(size_t, double)> go = [&](size_t t, double sum) {
    if (current.size() == pairs) {
      if (sum < best_sum) best_sum = sum, best = current;
      return;
    }
    if (t == truths.size()) return;
    for (size_t p = 0; p < preds.size(); ++p) {
      if (used[p]) continue;
      used[p] = 1;
      const double d = cv::norm(truths[t].p - preds[p].p);
      current.push_back({t, p, d});
      go(t + 1, sum + d);
      current.pop_back();
      used[p] = 0;
    }
    if (truths.size() - t > pairs - current.size()) go(t + 1, sum);  // leave truth t unmatched
  };
  go(0, 0.0);
  return best;
}

struct Score {
  std::vector<double> dx, dy, d;
  int64_t truths = 0, predictions = 0, frames = 0;
  std::map<double, int64_t> tp;  // radius -> true positives
  std::vector<std::vector<Pair>> pairs_per_frame;
  std::vector<int64_t> truths_per_frame, preds_per_frame;
  int id_switches = 0, id_mismatch = 0, id_frames = 0;
  std::map<std::string, std::string> last_track;
  double seconds = 0;
};

void addFrame(Score& s, const std::vector<Truth>& truths, const std::vector<Prediction>& preds) {
  const std::vector<Pair> pairs = match(truths, preds);
  ++s.frames;
  s.truths += truths.size();
  s.predictions += preds.size();
  for (const Pair& p : pairs) {
    s.dx.push_back(preds[p.prediction].p.x - truths[p.truth].p.x);
    s.dy.push_back(preds[p.prediction].p.y - truths[p.truth].p.y);
    s.d.push_back(p.d);
    const std::string& track = preds[p.prediction].tool;
    if (track.empty() || p.d > 20) continue;
    // Identity: which track holds each true instrument, frame after frame.
    ++s.id_frames;
    s.id_mismatch += track != truths[p.truth].tool;
    auto it = s.last_track.find(truths[p.truth].tool);
    if (it != s.last_track.end() && it->second != track) ++s.id_switches;
    s.last_track[truths[p.truth].tool] = track;
  }
  s.pairs_per_frame.push_back(pairs);
}

double rms(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return v.empty() ? 0 : std::sqrt(s / v.size());
}

double percentileOf(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1))];
}

struct Rates {
  double tpr, ppv;
};
Rates ratesAt(const Score& s, double radius) {
  int64_t tp = 0;
  for (const auto& pairs : s.pairs_per_frame)
    for (const Pair& p : pairs) tp += p.d <= radius;
  return {s.truths ? static_cast<double>(tp) / s.truths : 0,
          s.predictions ? static_cast<double>(tp) / s.predictions : 0};
}

double threadSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

void report(const Args& args, const std::string& mode, const Score& s, nlohmann::json& rows) {
  const double rx = rms(s.dx), ry = rms(s.dy), radius = std::hypot(rx, ry);
  const Rates r0 = ratesAt(s, radius), r10 = ratesAt(s, 10), r20 = ratesAt(s, 20),
              r30 = ratesAt(s, 30);
  const double ms = s.frames ? 1000 * s.seconds / s.frames : 0;
  const std::string ids = args.truth.empty() || mode == "detector"
                              ? "-"
                              : std::to_string(s.id_switches) + " (" +
                                    std::to_string(s.id_mismatch) + "/" +
                                    std::to_string(s.id_frames) + " swapped)";
  std::printf("| %s | %s | %lld | %lld | %.2f | %.2f | %.2f | %.1f: %.3f / %.3f | %.3f / %.3f | "
              "%.3f / %.3f | %.3f / %.3f | %s | %.2f |\n",
              args.name.c_str(), mode.c_str(), static_cast<long long>(s.frames),
              static_cast<long long>(s.truths), rx, ry, percentileOf(s.d, 0.5), radius, r0.tpr,
              r0.ppv, r10.tpr, r10.ppv, r20.tpr, r20.ppv, r30.tpr, r30.ppv, ids.c_str(), ms);
  nlohmann::json row = {{"name", args.name}, {"mode", mode}, {"frames", s.frames},
                        {"truths", s.truths}, {"predictions", s.predictions},
                        {"pairs", s.d.size()}, {"rmse_x", rx},
                        {"rmse_y", ry}, {"median_px", percentileOf(s.d, 0.5)},
                        {"radius_px", radius}, {"ms_per_frame", ms}};
  const std::pair<const char*, Rates> radii[] = {{"r", r0}, {"10", r10}, {"20", r20}, {"30", r30}};
  for (const auto& [key, r] : radii) row["within"][key] = {{"tpr", r.tpr}, {"ppv", r.ppv}};
  if (!args.truth.empty() && mode != "detector")
    row["identity"] = {{"switches", s.id_switches}, {"swapped_frames", s.id_mismatch},
                       {"matched_frames", s.id_frames}};
  rows.push_back(row);
  if (args.csv.empty()) return;
  std::ofstream out(args.csv, std::ios::app);
  out << args.name << "," << mode << "," << s.frames << "," << s.truths << "," << s.predictions
      << "," << rx << "," << ry << "," << percentileOf(s.d, 0.5) << "," << radius << "," << r0.tpr
      << "," << r0.ppv << "," << r10.tpr << "," << r10.ppv << "," << r20.tpr << "," << r20.ppv
      << "," << r30.tpr << "," << r30.ppv << "," << s.id_switches << "," << ms << "\n";
}

// --show DIR: the frame with the truths (green rings), the detector's candidates (red: tip,
// shaft direction, box; weak ones dark red) and the tracker's tips (blue: visible, cyan:
// occluded), written when a detection misses its truth by more than --show-min-px or the
// counts differ. Drawn at 2x so that pixels can be seen.
void showFrame(const Args& args, const Frame& frame, const std::vector<Truth>& truth,
               const std::vector<ToolCandidate>& candidates, double min_score,
               const std::vector<ToolState>& states, const Score& det) {
  const std::vector<Pair>& pairs = det.pairs_per_frame.back();
  bool bad = pairs.size() != truth.size() ||
             std::count_if(candidates.begin(), candidates.end(), [&](const ToolCandidate& c) {
               return c.score >= min_score;
             }) != static_cast<long>(truth.size());
  for (const Pair& p : pairs) bad |= p.d > args.show_min_px;
  if (!bad) return;
  constexpr int kScale = 2;
  cv::Mat big;
  cv::resize(frame.image, big, {}, kScale, kScale, cv::INTER_NEAREST);
  const auto at = [](cv::Point2d p) {
    return cv::Point(cvRound((p.x + 0.5) * kScale - 0.5), cvRound((p.y + 0.5) * kScale - 0.5));
  };
  for (const Truth& t : truth) cv::circle(big, at(t.p), 7, {0, 255, 0}, 1, cv::LINE_AA);
  for (const ToolCandidate& c : candidates) {
    const cv::Scalar colour = c.score >= min_score ? cv::Scalar(0, 0, 255) : cv::Scalar(0, 0, 120);
    cv::drawMarker(big, at(c.tip_px), colour, cv::MARKER_CROSS, 12, 1);
    cv::line(big, at(c.tip_px), at(c.tip_px + cv::Point2d(c.shaft_dir) * 40), colour, 1);
    cv::rectangle(big, cv::Rect(at(c.box_px.tl()), at(c.box_px.br())), colour, 1);
  }
  for (const ToolState& s : states)
    if (s.visibility != ToolVisibility::kOutOfView)
      cv::drawMarker(big, at(s.tip_px),
                     s.visibility == ToolVisibility::kVisible ? cv::Scalar(255, 0, 0)
                                                              : cv::Scalar(255, 255, 0),
                     cv::MARKER_TILTED_CROSS, 10, 1);
  char name[64];
  std::snprintf(name, sizeof(name), "frame_%04lld.png", static_cast<long long>(frame.index));
  writePng(std::filesystem::path(args.show) / name, big);
}

int runAccuracy(const Args& args, nlohmann::json& rows) {
  const FrameTruths truths = !args.truth.empty() ? readSynthTruth(args.truth)
                                                 : fromLabels(readTipLabels(args.labels));
  const FrameRange range = parseFrameRange("--frames", args.frames);
  auto raw = createToolDetector(args.detector);
  ToolTrackerParams tp;
  if (args.min_score >= 0) tp.min_score = args.min_score;
  if (args.max_carried_speed >= 0) tp.max_carried_speed_mm_s = args.max_carried_speed;
  if (args.max_occluded_s >= 0) tp.max_occluded_s = args.max_occluded_s;
  if (args.reacquire >= 0) tp.reacquire_after_frames = args.reacquire;
  if (args.kalman_r >= 0) tp.kalman.r = args.kalman_r;
  if (args.kalman_q >= 0) tp.kalman.q = args.kalman_q;
  tp.tools = args.tools == 1 ? std::vector<std::string>{"left"}
                             : std::vector<std::string>{"left", "right"};
  ToolTracker tracker(createToolDetector(args.detector), tp);
  std::ofstream dump;
  if (!args.dump.empty()) {
    dump.open(args.dump);
    dump << "frame,mode,truth_tool,truth_x,truth_y,pred_tool,pred_x,pred_y,d\n";
  }
  Score det, trk;
  if (!args.show.empty()) std::filesystem::create_directories(args.show);
  auto source = openFrameSource(args.video);
  while (auto frame = source->read()) {
    if (frame->index >= range.end) break;
    // The tracker sees every frame from the start; only frames in range are scored.
    double t0 = threadSeconds();
    const std::vector<ToolState> states = tracker.update(*frame);
    const double tracker_s = threadSeconds() - t0;
    if (!range.contains(frame->index)) continue;
    t0 = threadSeconds();
    std::vector<ToolCandidate> candidates = raw->detect(frame->image);
    det.seconds += threadSeconds() - t0;
    trk.seconds += tracker_s;
    const auto it = truths.find(frame->index);
    const std::vector<Truth> none, &truth = it == truths.end() ? none : it->second;
    std::vector<Prediction> from_detector, from_tracker;
    // A detector that labels its candidates gives its best one per instrument; else the best
    // N. Candidates come best first.
    std::set<std::string> labels_taken;
    for (const ToolCandidate& c : candidates) {
      if (c.score < tp.min_score || static_cast<int>(from_detector.size()) >= args.tools) continue;
      if (!c.label.empty() && !labels_taken.insert(c.label).second) continue;
      from_detector.push_back({c.label, c.tip_px});  // the label shows in --dump only
    }
    for (const ToolState& s : states)
      if (s.visibility != ToolVisibility::kOutOfView) from_tracker.push_back({s.id, s.tip_px});
    addFrame(det, truth, from_detector);
    addFrame(trk, truth, from_tracker);
    if (!args.show.empty()) showFrame(args, *frame, truth, candidates, tp.min_score, states, det);
    if (dump.is_open()) {
      for (const auto& [mode, preds, score] :
           {std::tuple{"detector", &from_detector, &det}, std::tuple{"tracker", &from_tracker, &trk}}) {
        for (const Pair& p : score->pairs_per_frame.back())
          dump << frame->index << "," << mode << "," << truth[p.truth].tool << ","
               << truth[p.truth].p.x << "," << truth[p.truth].p.y << ","
               << (*preds)[p.prediction].tool << "," << (*preds)[p.prediction].p.x << ","
               << (*preds)[p.prediction].p.y << "," << p.d << "\n";
        if (preds->size() < truth.size() || preds->size() > truth.size())
          dump << frame->index << "," << mode << ",count," << truth.size() << ",,"
               << preds->size() << ",,,\n";
      }
    }
  }
  report(args, "detector", det, rows);
  report(args, "tracker", trk, rows);
  return 0;
}

// Time per frame of the full tracker at three sizes, on frames of the video resized to each.
int runTiming(const Args& args, nlohmann::json& rows) {
  cv::setNumThreads(1);  // one core, as the target says
  std::vector<cv::Mat> frames;
  std::vector<int64_t> pts;
  auto source = openFrameSource(args.video);
  while (auto f = source->read()) {
    frames.push_back(f->image.clone());
    pts.push_back(f->pts_us);
    if (static_cast<int>(frames.size()) >= args.timing_frames) break;
  }
  if (frames.empty()) throw Error(args.video + ": no frames");
  for (const cv::Size size : {cv::Size(384, 288), cv::Size(1280, 720), cv::Size(1920, 1080)}) {
    std::vector<cv::Mat> resized;
    for (const cv::Mat& f : frames) {
      cv::Mat r;
      cv::resize(f, r, size, 0, 0, f.cols > size.width ? cv::INTER_AREA : cv::INTER_LINEAR);
      resized.push_back(r);
    }
    auto detector = createToolDetector(args.detector);
    ToolTracker tracker(createToolDetector(args.detector));
    double det_s = 0, trk_s = 0;
    std::vector<double> per_frame;
    for (size_t i = 0; i < resized.size(); ++i) {
      double t0 = threadSeconds();
      detector->detect(resized[i]);
      det_s += threadSeconds() - t0;
      t0 = threadSeconds();
      tracker.update(resized[i], pts[i]);
      const double dt = threadSeconds() - t0;
      trk_s += dt;
      per_frame.push_back(dt * 1000);
    }
    std::printf("| %s | %dx%d | %zu | %.2f | %.2f | %.2f |\n", args.detector.c_str(), size.width,
                size.height, resized.size(), 1000 * det_s / resized.size(),
                1000 * trk_s / resized.size(), percentileOf(per_frame, 0.95));
    rows.push_back({{"detector", args.detector},
                    {"size", std::to_string(size.width) + "x" + std::to_string(size.height)},
                    {"frames", resized.size()},
                    {"detector_ms", 1000 * det_s / resized.size()},
                    {"tracker_ms", 1000 * trk_s / resized.size()},
                    {"tracker_p95_ms", percentileOf(per_frame, 0.95)}});
  }
  return 0;
}

}  // namespace
}  // namespace lapar

int main(int argc, char** argv) {
  lapar::Args args;
  CLI::App app{"eval_tips: accuracy and speed of lapar's instrument-tip tracking"};
  app.add_option("--video", args.video, "Video to run on")->required();
  app.add_option("--truth", args.truth, "lapar synth --truth CSV (exact tips)");
  app.add_option("--labels", args.labels, "Tip labels CSV (frame,tool,x_px,y_px)");
  app.add_option("--detector", args.detector, "shaft (default), marker, or a model/marker file");
  app.add_option("--frames", args.frames, "Frames to score, FIRST:END (all by default)");
  app.add_option("--tools", args.tools, "Instruments tracked: 1 or 2 (default 2)");
  app.add_option("--name", args.name, "Row name in the table");
  app.add_option("--min-score", args.min_score, "Candidates below this score are ignored");
  app.add_option("--max-carried-speed", args.max_carried_speed,
                 "Carried tips faster than this (mm/s) are not reported (0: any)");
  app.add_option("--max-occluded-s", args.max_occluded_s, "Seconds a tip is carried unseen");
  app.add_option("--reacquire-after", args.reacquire,
                 "Frames unseen after which a track jumps to a new detection of its hand (0: never)");
  app.add_option("--kalman-r", args.kalman_r, "Tracker measurement noise (mm², default 0.49)");
  app.add_option("--kalman-q", args.kalman_q, "Tracker process noise (mm², default 0.1)");
  app.add_option("--csv", args.csv, "Append the numbers to this CSV");
  app.add_option("--dump", args.dump, "Write every matched pair to this CSV");
  app.add_option("--show", args.show,
                 "Write the frames where the detector misses (PNG, truths and predictions drawn) "
                 "into this folder");
  app.add_option("--show-min-px", args.show_min_px, "--show: a miss is farther than this (3)");
  app.add_flag("--timing", args.timing, "Time the tracker at 384x288, 720p and 1080p");
  app.add_option("--timing-frames", args.timing_frames, "Frames timed (default 60)");
  app.add_option("--json", args.json, "Also write the rows and a run header to this JSON file");
  app.add_option("--commit", args.commit, "The source's commit, for --json's run header");
  CLI11_PARSE(app, argc, argv);
  try {
    nlohmann::json doc = {{"program", "eval_tips"},
                          {"run", lapar::runInfo(argc, argv, args.commit)},
                          {"kind", args.timing ? "timing" : "accuracy"},
                          {"rows", nlohmann::json::array()}};
    if (!args.timing && args.truth.empty() == args.labels.empty())
      throw lapar::UsageError("give exactly one of --truth and --labels");
    const int rc = args.timing ? lapar::runTiming(args, doc["rows"])
                               : lapar::runAccuracy(args, doc["rows"]);
    if (!args.json.empty()) lapar::writeJsonFile(args.json, doc);
    return rc;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "eval_tips: %s\n", e.what());
    return 1;
  }
}
