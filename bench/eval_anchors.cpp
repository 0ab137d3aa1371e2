// eval_anchors: accuracy of lapar's anchors against the thesis baseline, CSRT and KCF on
// sequences with exact ground truth (see eval_anchors_scenes.h for the sequences and
// eval_anchors_metrics.h for what is counted). Prints one markdown table; --csv writes the same
// numbers machine-readably, --json too (with a run header), --plot an error-vs-time plot (PNG)
// of the drift sequence.
//
//   eval_anchors --data ../shared/data [--synth-dir DIR] [--groups pan,zoom] [--methods lapar]
#include <CLI/CLI.hpp>
#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "app/synth/synth_scene.h"
#include "bench/eval_anchors_metrics.h"
#include "bench/eval_anchors_render.h"
#include "bench/eval_anchors_scenes.h"
#include "bench/run_info.h"
#include "media/error.h"
#include "media/frame_source.h"
#include "media/media_log.h"
#include "media/geometry.h"
#include "tracking/anchor/anchor_geometry.h"
#include "tracking/anchor/anchor_tracker.h"

namespace lapar {
namespace {

constexpr double kPi = std::numbers::pi;
const cv::Vec2d kTilt{0.08, -0.05};  // a little perspective in every warped view

struct Args {
  std::string data = "../shared/data", synth_dir, groups = "all", methods = "lapar,thesis,csrt,kcf";
  std::string size = "1920x1080", csv, plot, plot_group = "drift60";
  std::string dump_dir;  // PNGs of lapar's failing anchor-frames
  std::string frames_dir;  // PNGs of every sequence's frames, 2 s apart (to look at them)
  std::string label;     // appended to the group names of the output (a second set of runs)
  std::string json, commit;  // --json output and the commit named in its run header
  std::string synth_size = "1280x720", textures = "endovis,opencv,surgt";
  double seconds = 10.0, synth_seconds = 10.0, radius = 60.0;
  int anchors = 4;
  bool log_failures = false;
  std::string ablate;  // lapar with one rule turned off (see ablatedParams)
  std::string render_with;  // lapar executable for the lesson-render measure (tissue groups)
  std::string render_dir = "eval_render";
};

// lapar's parameters with the named rules (comma-separated) turned off, for the ablation table.
LaparTrackerParams ablatedParams(const std::string& rules) {
  LaparTrackerParams p;
  std::stringstream in(rules);
  std::string rule;
  while (std::getline(in, rule, ',')) {
    if (rule.empty()) continue;
    if (rule == "glare") p.templ.glare_level = 256, p.background.glare_level = 256;
    else if (rule == "relative-texture") p.templ.relative_texture = 0;
    else if (rule == "background-prediction") p.background_prediction = false;
    else if (rule == "carry") p.carry_max_frames = 0;
    else if (rule == "register-from-background") p.register_from_background = false;
    else if (rule == "keep-features") p.background.keep_fraction = 0;
    else if (rule == "carry-by-appearance") p.carry_by_appearance = false;
    else throw UsageError("--ablate: unknown rule " + rule +
                          " (glare, relative-texture, background-prediction, carry, "
                          "carry-by-appearance, register-from-background, keep-features)");
  }
  return p;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

cv::Mat readImage(const std::string& path) {
  cv::Mat m = cv::imread(path, cv::IMREAD_COLOR);
  if (m.empty()) throw Error(path + ": cannot read the image");
  return m;
}

cv::Mat firstFrame(const std::string& path, int index) {
  auto source = openFrameSource(path);
  for (int i = 0; i <= index; ++i) {
    auto f = source->read();
    if (!f) throw Error(path + ": too few frames");
    if (i == index) return f->image.clone();
  }
  return {};
}

// Real tissue: the EndoVis frame without its black pillarbox, 2x.
cv::Mat endovisTexture(const std::string& data) {
  const cv::Mat frame = readImage(data + "/endovis17-clip/frame.png");
  cv::Mat out;
  cv::resize(frame(cv::Rect(335, 45, 1250, 995)), out, cv::Size(), 2.0, 2.0, cv::INTER_CUBIC);
  return out;
}

// Real tissue with little texture and wet highlights: the SurgT stereo video's first left view,
// 2x.
cv::Mat surgtTexture(const std::string& data) {
  const cv::Mat frame = firstFrame(data + "/surgt-stereo/video.mp4", 0);
  cv::Mat out;
  cv::resize(frame(cv::Rect(0, 0, frame.cols / 2, frame.rows)), out, cv::Size(), 2.0, 2.0,
             cv::INTER_CUBIC);
  return out;
}

// OpenCV's sample pictures (graffiti, plants, a cluttered desk, a cartoon) in a 2x2 mosaic.
cv::Mat opencvTexture(const std::string& data) {
  const std::string d = data + "/opencv-samples/";
  const std::vector<cv::Mat> tiles = {readImage(d + "graf1.png"), readImage(d + "aloeL.jpg"),
                                      readImage(d + "box_in_scene.png"),
                                      firstFrame(d + "Megamind.avi", 60)};
  cv::Mat mosaic(1600, 2000, CV_8UC3);
  for (int i = 0; i < 4; ++i) {
    cv::Mat tile;
    cv::resize(tiles[i], tile, cv::Size(1000, 800), 0, 0, cv::INTER_CUBIC);
    tile.copyTo(mosaic(cv::Rect((i % 2) * 1000, (i / 2) * 800, 1000, 800)));
  }
  cv::Mat out;
  cv::resize(mosaic, out, cv::Size(), 1.25, 1.25, cv::INTER_CUBIC);
  return out;
}

// Real cholecystectomy tissue: four frames of the cholec-train video (a second apart and more),
// their borders cut, in a 2x2 mosaic at 1.5x.
cv::Mat cholecTexture(const std::string& data) {
  const std::string video = data + "/cholec-train/video.mp4";
  cv::Mat mosaic(2 * 272, 2 * 368, CV_8UC3);
  const int frames[] = {0, 150, 300, 399};
  for (int i = 0; i < 4; ++i)
    firstFrame(video, frames[i])(cv::Rect(8, 8, 368, 272))
        .copyTo(mosaic(cv::Rect((i % 2) * 368, (i / 2) * 272, 368, 272)));
  cv::Mat out;
  cv::resize(mosaic, out, cv::Size(), 1.5, 1.5, cv::INTER_CUBIC);
  return out;
}

// The tissue-* groups' textures, at the scale a 640x480 endoscope would see them.
cv::Mat tissueTexture(const std::string& name, const std::string& data) {
  if (name == "cholec") return cholecTexture(data);
  if (name == "endovis") return readImage(data + "/endovis17-clip/frame.png")(cv::Rect(335, 45, 1250, 995)).clone();
  if (name == "surgt") {
    const cv::Mat frame = firstFrame(data + "/surgt-stereo/video.mp4", 0);
    return frame(cv::Rect(0, 0, frame.cols / 2, frame.rows)).clone();
  }
  throw UsageError("--textures: no tissue texture " + name + " (cholec, endovis, surgt)");
}

double wave(double t, double period, double phase = 0) {
  return std::sin(2 * kPi * t / period + phase);
}

// A shaft of `width` whose tip is at `tip`, lying along `direction` (pointing away from the tip).
std::vector<cv::Point2d> shaft(const cv::Point2d& tip, double angle, double width) {
  const cv::Point2d d(std::cos(angle), std::sin(angle)), n(-d.y, d.x);
  const double length = 2500;
  return {tip + n * (width / 2), tip + n * (width / 2) + d * length,
          tip - n * (width / 2) + d * length, tip - n * (width / 2)};
}

// Shake: three sinusoids per axis, scaled so that the fastest frame-to-frame move is max_px.
CameraPath shakePath(cv::Point2d c0, double fps, double seconds, double max_px) {
  auto raw = [](double t) {
    return cv::Point2d(std::sin(2 * kPi * 2.3 * t) + 0.6 * std::sin(2 * kPi * 3.7 * t + 1) +
                           0.4 * std::sin(2 * kPi * 5.1 * t + 2),
                       std::sin(2 * kPi * 2.9 * t + 0.5) + 0.6 * std::sin(2 * kPi * 4.3 * t + 2) +
                           0.4 * std::sin(2 * kPi * 1.7 * t + 3));
  };
  double fastest = 0;
  for (int k = 1; k < seconds * fps; ++k)
    fastest = std::max(fastest, cv::norm(raw(k / fps) - raw((k - 1) / fps)));
  const double a = max_px / fastest;
  return [=](double t) {
    CameraState c;
    c.centre = c0 + raw(t) * a + cv::Point2d(100 * wave(t, 10), 0);
    c.roll_rad = 0.05 * std::sin(2 * kPi * 3.1 * t);
    c.perspective = kTilt;
    return c;
  };
}

CameraPath simplePath(cv::Point2d c0, std::function<void(double, CameraState&)> f) {
  return [=](double t) {
    CameraState c;
    c.centre = c0;
    c.perspective = kTilt;
    f(t, c);
    return c;
  };
}

struct Group {
  std::string name;
  bool camera_motion = false;  // the camera-motion accuracy targets apply
  Counting counting = Counting::kTrackable;
};

// The tissue-* groups reproduce the project's independent evaluation: 640x480, anchors of
// radius 40 px, every frame with the anchor's point in view counted.
const cv::Size kTissueSize{640, 480};
constexpr double kTissueRadiusPx = 40;
bool isTissueGroup(const std::string& name) { return name.rfind("tissue-", 0) == 0; }

const std::vector<Group> kGroups = {
    {"pan", true},         {"tilt", true},         {"diagonal", true},     {"zoom", true},
    {"roll", true},        {"shake", true},        {"light", false},       {"blur", false},
    {"noise", false},      {"occlusion", false},   {"full-occlusion", false},
    {"out-of-view", false}, {"drift60", false},    {"graf", false},
    {"synth-pan", true},   {"synth-tilt", true},   {"synth-diagonal", true}, {"synth-zoom", true},
    {"synth-roll", true},  {"synth-shake", true},  {"synth-mixed", true},
    {"tissue-mixed", true, Counting::kEveryFrame},      {"tissue-shake", true, Counting::kEveryFrame},
    {"tissue-breathing", false, Counting::kEveryFrame}, {"tissue-sweep", false, Counting::kEveryFrame},
    {"tissue-light", false, Counting::kEveryFrame},     {"tissue-exit", false, Counting::kEveryFrame},
    {"tissue-fast", false, Counting::kEveryFrame},      {"tissue-specular", false, Counting::kEveryFrame},
};

// What every warped sequence of a group and texture shares.
WarpedOptions baseOptions(const std::string& group, const std::string& texture_name,
                          const cv::Mat& texture, const Args& args, cv::Size size,
                          double radius_px) {
  WarpedOptions o;
  o.name = group + "/" + texture_name;
  o.group = group;
  o.texture = texture;
  o.size = size;
  o.frames = static_cast<int>(args.seconds * o.fps);
  o.anchors = args.anchors;
  o.radius_px = radius_px;
  o.seed = std::hash<std::string>{}(o.name);
  return o;
}

WarpedOptions warpedOptions(const std::string& group, const std::string& texture_name,
                            const cv::Mat& texture, const Args& args, cv::Size size) {
  WarpedOptions o = baseOptions(group, texture_name, texture, args, size,
                                args.radius * size.height / 1080.0);
  const cv::Point2d c0(texture.cols / 2.0, texture.rows / 2.0);
  const double r = o.radius_px;
  if (group == "pan") {
    o.camera = simplePath(c0, [](double t, CameraState& c) { c.centre.x += 350 * wave(t, 5); });
  } else if (group == "tilt") {
    o.camera = simplePath(c0, [](double t, CameraState& c) { c.centre.y += 250 * wave(t, 5); });
  } else if (group == "diagonal") {
    o.camera = simplePath(c0, [](double t, CameraState& c) {
      c.centre += cv::Point2d(300, 220) * wave(t, 5);
    });
  } else if (group == "zoom") {
    o.camera = simplePath(c0, [](double t, CameraState& c) {
      c.zoom = std::exp(0.5 * wave(t, 6));
      c.centre += cv::Point2d(60 * wave(t, 7), 40 * wave(t, 9, 1));
    });
  } else if (group == "roll") {
    o.camera = simplePath(c0, [](double t, CameraState& c) {
      c.roll_rad = 0.8 * wave(t, 6);
      c.centre += cv::Point2d(60 * wave(t, 7), 40 * wave(t, 9, 1));
    });
  } else if (group == "shake") {
    o.camera = shakePath(c0, o.fps, args.seconds, 60.0 * size.height / 1080.0);
  } else if (group == "light") {
    o.camera = simplePath(c0, [](double t, CameraState& c) { c.centre.x += 200 * wave(t, 8); });
    o.gain = [](double t) { return 1.0 + 0.4 * wave(t, 3); };
  } else if (group == "blur") {
    o.camera = simplePath(c0, [](double t, CameraState& c) {
      c.centre += cv::Point2d(200, 150) * wave(t, 8);
    });
    o.blur_sigma = [](double t) { return 1.5 * (1 - std::cos(2 * kPi * t / 4)); };
  } else if (group == "noise") {
    o.camera = simplePath(c0, [](double t, CameraState& c) { c.centre.x += 200 * wave(t, 8); });
    o.noise_sigma = 12.0;
  } else if (group == "occlusion") {
    o.camera = simplePath(c0, [](double t, CameraState& c) { c.centre.x += 150 * wave(t, 9); });
    // Per anchor an instrument as wide as the region, coming from the frame's edge, whose tip
    // moves between 3 radii away and the anchor's centre (half the region covered), swaying.
    const cv::Point2d mid(size.width / 2.0, size.height / 2.0);
    o.occluders = [r, mid](double t, const std::vector<cv::Point2d>& points) {
      std::vector<std::vector<cv::Point2d>> out;
      for (size_t i = 0; i < points.size(); ++i) {
        // Slides in from far away over 0.5 s, then goes back and forth.
        const double start = 0.5 + 0.5 * i, local = t - start;
        if (local < -0.5) continue;
        const double angle = std::atan2(points[i].y - mid.y, points[i].x - mid.x) + 0.3;
        const double d = local < 0 ? r * (3 - 24 * local)
                                   : r * (1.5 + 1.5 * std::cos(2 * kPi * local / 3));
        const double sway = 0.4 * std::sin(2 * kPi * std::max(local, 0.0) / 2.3) *
                            std::min(1.0, d / (3 * r));
        const cv::Point2d dir(std::cos(angle), std::sin(angle)), n(-dir.y, dir.x);
        out.push_back(shaft(points[i] + dir * d + n * (sway * r), angle, 2 * r));
      }
      return out;
    };
  } else if (group == "full-occlusion") {
    o.camera = simplePath(c0, [](double t, CameraState& c) {
      c.centre += cv::Point2d(250 * wave(t, 7), 120 * wave(t, 5));
    });
    // Each anchor in turn is covered completely for a second by a wide instrument from the
    // frame's edge, while the camera moves on.
    const cv::Point2d mid(size.width / 2.0, size.height / 2.0);
    o.occluders = [r, mid](double t, const std::vector<cv::Point2d>& points) {
      std::vector<std::vector<cv::Point2d>> out;
      for (size_t i = 0; i < points.size(); ++i) {
        const double start = 1.0 + 2.2 * i, local = t - start;
        double cover = 0;  // 0: clear, 1: fully covered
        if (local > 0 && local < 0.25) cover = local / 0.25;
        if (local >= 0.25 && local < 1.25) cover = 1;
        if (local >= 1.25 && local < 1.5) cover = (1.5 - local) / 0.25;
        if (cover <= 0) continue;
        const double angle = std::atan2(points[i].y - mid.y, points[i].x - mid.x);
        const cv::Point2d dir(std::cos(angle), std::sin(angle));
        const double d = 5 * r - cover * 6.5 * r;  // tip 5 r away .. 1.5 r past the centre
        out.push_back(shaft(points[i] + dir * d, angle, 3 * r));
      }
      return out;
    };
  } else if (group == "out-of-view") {
    o.camera = simplePath(c0, [](double t, CameraState& c) { c.centre.x += 1400 * wave(t, 10); });
  } else if (group == "drift60") {
    o.frames = static_cast<int>(60 * o.fps);
    o.camera = simplePath(c0, [](double t, CameraState& c) {
      // Whole cycles over 60 s: the camera is back where it started at the end.
      c.centre += cv::Point2d(300 * wave(t, 60) + 120 * wave(t, 20),
                              200 * wave(t, 30) + 80 * wave(t, 12));
      c.zoom = std::exp(0.3 * wave(t, 30));
      c.roll_rad = 0.3 * wave(t, 20);
    });
  } else {
    throw UsageError("no warped sequence for group " + group);
  }
  return o;
}

// Two instruments through trocars below the picture, pivoting and sliding in and out so that
// their shafts sweep over most of the frame (each anchor is crossed, some fully covered).
OccluderPath sweepingInstruments(cv::Size size) {
  const double w = size.width, h = size.height;
  return [w, h](double t, const std::vector<cv::Point2d>&) {
    std::vector<std::vector<cv::Point2d>> out;
    const struct { cv::Point2d trocar; double base, swing, period, phase; } tools[] = {
        {{-0.25 * w, 1.35 * h}, -0.75, 0.45, 3.4, 0.0},
        {{1.25 * w, 1.35 * h}, -2.39, 0.45, 4.1, 1.7}};
    for (const auto& tool : tools) {
      const double angle = tool.base + tool.swing * wave(t, tool.period, tool.phase);
      const double depth = (0.75 + 0.3 * wave(t, 1.7 * tool.period, tool.phase)) * 1.25 * h;
      const cv::Point2d dir(std::cos(angle), std::sin(angle));
      // shaft() lies along its angle away from the tip: back towards the trocar.
      out.push_back(shaft(tool.trocar + dir * depth, angle + kPi, 0.075 * w));
    }
    return out;
  };
}

WarpedOptions tissueOptions(const std::string& group, const std::string& texture_name,
                            const cv::Mat& texture, const Args& args) {
  WarpedOptions o = baseOptions(group, texture_name, texture, args, kTissueSize, kTissueRadiusPx);
  o.motion_blur = true;     // real endoscopes blur along the motion at every speed
  o.mirror_texture = true;  // tissue all round, however far the camera travels
  const cv::Point2d c0(texture.cols / 2.0, texture.rows / 2.0);
  auto slow = [c0](double ax, double ay) {
    return simplePath(c0, [=](double t, CameraState& c) {
      c.centre += cv::Point2d(ax * wave(t, 7), ay * wave(t, 5, 1));
    });
  };
  if (group == "tissue-mixed") {
    o.camera = simplePath(c0, [](double t, CameraState& c) {
      c.centre += cv::Point2d(150 * wave(t, 6), 90 * wave(t, 8, 1));
      c.zoom = std::exp(0.25 * wave(t, 7, 0.5));
      c.roll_rad = 0.3 * wave(t, 9, 2);
    });
  } else if (group == "tissue-shake") {
    o.camera = shakePath(c0, o.fps, args.seconds, 20.0);
  } else if (group == "tissue-breathing") {
    o.camera = slow(60, 30);
    o.breathing.amplitude_px = 6;
  } else if (group == "tissue-sweep") {
    o.camera = slow(60, 30);
    o.occluders = sweepingInstruments(o.size);
  } else if (group == "tissue-light") {
    o.camera = slow(100, 40);
    // Auto-exposure: a slow swing, steps, and the vignetting changing with them (+-40 %).
    o.gain = [](double t) { return 1.0 + 0.28 * wave(t, 3) + 0.1 * (wave(t, 2.1) > 0 ? 1 : -1); };
    o.vignette = [](double t) { return 0.15 + 0.15 * wave(t, 5, 0.5); };
  } else if (group == "tissue-exit") {
    o.camera = simplePath(c0, [](double t, CameraState& c) {
      c.centre += cv::Point2d(600 * wave(t, 10), 60 * wave(t, 7));
    });
  } else if (group == "tissue-fast") {
    // Up to about 30 px per frame.
    o.camera = simplePath(c0, [](double t, CameraState& c) {
      c.centre += cv::Point2d(250 * wave(t, 1.8), 120 * wave(t, 2.7, 0.5));
    });
  } else if (group == "tissue-specular") {
    o.camera = slow(100, 60);
    o.speculars = true;
    o.exposure_jitter = 0.12;
  } else {
    throw UsageError("no tissue sequence for group " + group);
  }
  return o;
}

// Time this thread spent on a core: other work on a shared machine does not count.
double threadSeconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + t.tv_nsec * 1e-9;
}

struct MethodRun {
  TrackerMethod method;
  std::unique_ptr<AnchorTracker> tracker;
  std::vector<AnchorScorer> scorers;
  MethodScore score;
  std::vector<double> trace;  // mean error per frame (NaN when not reported), for the plot
};

struct Results {
  std::map<std::string, std::map<std::string, MethodScore>> by_group;  // group -> method
  std::map<std::string, std::vector<double>> traces;                    // method -> errors
  double trace_fps = 30;
  std::map<std::string, RenderScore> render;  // group -> the lesson-render measure
};

// One line per anchor-frame that counts against a method: trackable but not within 24 px, or
// reported while off by more than 24 px.
bool logFailure(const EvalSequence& seq, TrackerMethod m, int frame, const AnchorTruth& truth,
                const AnchorState& state, const cv::Point2d& p, Counting counting) {
  const bool pose = hasPose(state.status);
  const double error =
      pose ? cv::norm(applyHomography(state.reference_to_frame, p) - applyHomography(truth.h, p))
           : -1;
  const bool trackable = counting == Counting::kEveryFrame
                             ? truth.centre_inside
                             : truth.inside >= 0.98 && truth.occluded <= 0.5;
  if (!((trackable && !(pose && error <= kSuccessPx)) || (pose && error > kSuccessPx)))
    return false;
  std::fprintf(stderr, "failure %s %s frame %d %s %s error %.1f inside %.2f covered %.2f\n",
               seq.name().c_str(), toString(m).c_str(), frame, state.id.c_str(),
               toString(state.status).c_str(), error, truth.inside, truth.occluded);
  return true;
}

// The frame around a failing anchor: the true region in green, the reported one in red.
void dumpFailure(const std::string& dir, const EvalSequence& seq, const EvalFrame& f, int frame,
                 size_t anchor, const AnchorState& state) {
  const AnchorSpec& spec = seq.anchors()[anchor];
  cv::Mat img = f.frame.image.clone();
  auto draw = [&](const cv::Matx33d& h, const cv::Scalar& colour) {
    std::vector<cv::Point> pts;
    for (const auto& p : mapPoints(h, spec.region.outline))
      pts.emplace_back(cvRound(p.x), cvRound(p.y));
    cv::polylines(img, std::vector<std::vector<cv::Point>>{pts}, true, colour, 2, cv::LINE_AA);
  };
  draw(f.truth[anchor].h, {0, 255, 0});
  if (hasPose(state.status)) draw(state.reference_to_frame, {0, 0, 255});
  const cv::Point2d c = applyHomography(f.truth[anchor].h, spec.region.point);
  const cv::Rect2d extent = boundingBox(spec.region.outline);
  const int half = static_cast<int>(2 * std::max(extent.width, extent.height));
  const cv::Rect box = cv::Rect(cvRound(c.x) - half, cvRound(c.y) - half, 2 * half, 2 * half) &
                       cv::Rect(0, 0, img.cols, img.rows);
  if (box.empty()) return;
  std::string name = seq.name() + "_" + std::to_string(frame) + "_" + spec.id + ".png";
  std::replace(name.begin(), name.end(), '/', '_');
  cv::imwrite(dir + "/" + name, img(box));
}

void runSequence(EvalSequence& seq, const std::vector<TrackerMethod>& methods, bool drift,
                 bool trace, const Args& args, Results& results,
                 Counting counting = Counting::kTrackable) {
  int dumped = 0;
  std::vector<MethodRun> runs;
  for (TrackerMethod m : methods) {
    MethodRun run;
    run.method = m;
    run.tracker = createAnchorTracker(m, ablatedParams(args.ablate));
    for (const auto& a : seq.anchors()) run.tracker->addAnchor(a, seq.reference());
    run.scorers.assign(seq.anchors().size(), AnchorScorer(counting));
    runs.push_back(std::move(run));
  }
  const auto started = std::chrono::steady_clock::now();
  int frames = 0;
  while (auto f = seq.next()) {
    if (!args.frames_dir.empty() && frames % 60 == 0) {
      std::string name = seq.name() + "_" + std::to_string(frames) + ".png";
      std::replace(name.begin(), name.end(), '/', '_');
      cv::imwrite(args.frames_dir + "/" + name, f->frame.image);
    }
    for (auto& run : runs) {
      const double t0 = threadSeconds();
      const std::vector<AnchorState> states = run.tracker->update(f->frame);
      run.score.seconds += threadSeconds() - t0;
      ++run.score.updates;
      run.score.anchor_updates += static_cast<int64_t>(states.size());
      double sum = 0;
      int n = 0;
      for (size_t i = 0; i < states.size(); ++i) {
        const cv::Point2d p = seq.anchors()[i].region.point;
        run.scorers[i].add(f->truth[i], states[i], p, run.score);
        const bool failed =
            args.log_failures && logFailure(seq, run.method, frames, f->truth[i], states[i], p, counting);
        // A few per sequence, enough to see what went wrong.
        if (failed && !args.dump_dir.empty() && run.method == TrackerMethod::kLapar &&
            dumped < 12 && (dumped++, true))
          dumpFailure(args.dump_dir, seq, *f, frames, i, states[i]);
        if (hasPose(states[i].status)) {
          sum += cv::norm(applyHomography(states[i].reference_to_frame, p) -
                          applyHomography(f->truth[i].h, p));
          ++n;
        }
      }
      if (trace) run.trace.push_back(n ? sum / n : std::nan(""));
    }
    ++frames;
  }
  for (auto& run : runs) {
    for (auto& s : run.scorers) s.finish(run.score, drift);
    results.by_group[seq.group()][toString(run.method)].merge(run.score);
    if (trace) results.traces[toString(run.method)] = run.trace;
    std::fprintf(stderr,
                 "  %-26s %-6s success %6.2f%%  median %6.2f px  wrong %lld  not tracking %lld/%lld"
                 "  %.2f ms/frame\n",
                 seq.name().c_str(), toString(run.method).c_str(), 100 * run.score.successRate(),
                 run.score.percentile(0.5), static_cast<long long>(run.score.wrong_tracking),
                 static_cast<long long>(run.score.not_tracking),
                 static_cast<long long>(run.score.frames),
                 1e3 * run.score.seconds / std::max<int64_t>(1, run.score.updates));
  }
  results.trace_fps = seq.fps();
  std::fprintf(stderr, "%s: %d frames, %zu anchors, %.0f s\n", seq.name().c_str(), frames,
               seq.anchors().size(),
               std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
}

std::string fmt(const char* f, double v) {
  if (std::isnan(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof(b), f, v);
  return b;
}

std::string reacquireText(const MethodScore& s) {
  if (s.reacquire_frames.empty() && s.reacquire_never == 0) return "-";
  std::vector<int> r = s.reacquire_frames;
  std::sort(r.begin(), r.end());
  std::string text = r.empty() ? "never" : std::to_string(r[r.size() / 2]) + " / " +
                                               std::to_string(r.back());
  if (s.reacquire_never) text += " (" + std::to_string(s.reacquire_never) + " never)";
  return text;
}

std::string driftText(const MethodScore& s) {
  if (s.final_errors.empty() && s.final_lost == 0) return "-";
  std::vector<double> e = s.final_errors;
  std::sort(e.begin(), e.end());
  std::string text = e.empty() ? "lost" : fmt("%.2f", e[e.size() / 2]) + " / " + fmt("%.2f", e.back());
  if (s.final_lost) text += " (" + std::to_string(s.final_lost) + " lost)";
  return text;
}

void printTable(const Results& results, const std::vector<TrackerMethod>& methods,
                const std::vector<Group>& groups, std::FILE* out) {
  std::fprintf(out,
               "| group | method | within 24 px | median px | p95 px | δ_avg | tracking while "
               "> 24 px off | re-acquire frames (median / max) | drift px (median / max) | "
               "ms / frame |\n|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& g : groups) {
    auto it = results.by_group.find(g.name);
    if (it == results.by_group.end()) continue;
    for (TrackerMethod m : methods) {
      auto sit = it->second.find(toString(m));
      if (sit == it->second.end()) continue;
      const MethodScore& s = sit->second;
      std::fprintf(out, "| %s | %s | %s %% | %s | %s | %s | %s %% (%lld) | %s | %s | %s |\n",
                   g.name.c_str(), toString(m).c_str(), fmt("%.2f", 100 * s.successRate()).c_str(),
                   fmt("%.2f", s.percentile(0.5)).c_str(), fmt("%.2f", s.percentile(0.95)).c_str(),
                   fmt("%.3f", s.deltaAvg()).c_str(), fmt("%.2f", 100 * s.wrongRate()).c_str(),
                   static_cast<long long>(s.wrong_tracking), reacquireText(s).c_str(),
                   driftText(s).c_str(),
                   fmt("%.2f", 1e3 * s.seconds / std::max<int64_t>(1, s.updates)).c_str());
    }
  }
}

// Calls fn(group index, method, score) for every scored (group, method) in the table's order.
template <typename Fn>
void forEachScore(const Results& results, const std::vector<TrackerMethod>& methods,
                  const std::vector<Group>& groups, Fn fn) {
  for (size_t g = 0; g < kGroups.size(); ++g) {
    if (std::none_of(groups.begin(), groups.end(),
                     [&](const Group& x) { return x.name == kGroups[g].name; }))
      continue;
    auto it = results.by_group.find(kGroups[g].name);
    if (it == results.by_group.end()) continue;
    for (TrackerMethod m : methods) {
      auto sit = it->second.find(toString(m));
      if (sit != it->second.end()) fn(g, m, sit->second);
    }
  }
}

// One row per group and method, with the table's own text for re-acquisition and drift, so
// that runs over different groups can be merged into one table (eval_anchors.sh).
void writeCsv(const Results& results, const std::vector<TrackerMethod>& methods,
              const std::vector<Group>& groups, const std::string& label, const std::string& path) {
  std::ofstream out(path);
  out << "order,group,camera_motion,method,anchor_frames,trackable,success_rate,median_px,p95_px,"
         "delta_avg,wrong_frames,wrong_rate,reacquire,drift,ms_per_frame,ms_per_anchor\n";
  forEachScore(results, methods, groups, [&](size_t g, TrackerMethod m, const MethodScore& s) {
    // Labelled rows sort after the group's own.
    out << g * 10 + static_cast<int>(m) + (label.empty() ? 0 : 5) << ','
        << kGroups[g].name + label << ','
        << (kGroups[g].camera_motion ? 1 : 0) << ',' << toString(m) << ',' << s.frames << ','
        << s.trackable << ',' << s.successRate() << ',' << s.percentile(0.5) << ','
        << s.percentile(0.95) << ',' << s.deltaAvg() << ',' << s.wrong_tracking << ','
        << s.wrongRate() << ',' << reacquireText(s) << ',' << driftText(s) << ','
        << 1e3 * s.seconds / std::max<int64_t>(1, s.updates) << ','
        << 1e3 * s.seconds / std::max<int64_t>(1, s.anchor_updates) << '\n';
  });
}

// The CSV's rows as JSON objects (NaN becomes null), for bench/benchmarks_doc.py.
nlohmann::json jsonRows(const Results& results, const std::vector<TrackerMethod>& methods,
                        const std::vector<Group>& groups, const std::string& label) {
  nlohmann::json rows = nlohmann::json::array();
  forEachScore(results, methods, groups, [&](size_t g, TrackerMethod m, const MethodScore& s) {
    rows.push_back({{"order", g * 10 + static_cast<int>(m) + (label.empty() ? 0 : 5)},
                    {"group", kGroups[g].name + label},
                    {"camera_motion", kGroups[g].camera_motion},
                    {"method", toString(m)},
                    {"anchor_frames", s.frames},
                    {"trackable", s.trackable},
                    {"success_rate", s.successRate()},
                    {"median_px", s.percentile(0.5)},
                    {"p95_px", s.percentile(0.95)},
                    {"delta_avg", s.deltaAvg()},
                    {"wrong_frames", s.wrong_tracking},
                    {"wrong_rate", s.wrongRate()},
                    {"reacquire", reacquireText(s)},
                    {"drift", driftText(s)},
                    {"ms_per_frame", 1e3 * s.seconds / std::max<int64_t>(1, s.updates)},
                    {"ms_per_anchor", 1e3 * s.seconds / std::max<int64_t>(1, s.anchor_updates)}});
  });
  return rows;
}

// Error against time for each method (PNG), log scale, frames without a position left blank.
void writePlot(const Results& results, const std::string& path, const std::string& title) {
  const int w = 1000, h = 460, left = 70, right = 120, top = 44, bottom = 46;
  const double lo = std::log10(0.01), hi = std::log10(500.0);
  size_t n = 0;
  for (const auto& [m, t] : results.traces) n = std::max(n, t.size());
  if (n < 2) return;
  auto x = [&](size_t k) { return left + (w - left - right) * double(k) / double(n - 1); };
  auto y = [&](double e) {
    const double v = std::clamp(std::log10(std::max(e, 0.01)), lo, hi);
    return top + (h - top - bottom) * (hi - v) / (hi - lo);
  };
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  cv::putText(img, title, {left, 26}, font, 0.55, {0, 0, 0}, 1, cv::LINE_AA);
  for (double e : {0.01, 0.1, 1.0, 10.0, 24.0, 100.0}) {
    const int yy = cvRound(y(e));
    cv::line(img, {left, yy}, {w - right, yy},
             e == 24.0 ? cv::Scalar(60, 60, 220) : cv::Scalar(220, 220, 220), 1, cv::LINE_AA);
    cv::putText(img, fmt(e < 1 ? "%.2f" : "%.0f", e), {8, yy + 5}, font, 0.45, {0, 0, 0}, 1,
                cv::LINE_AA);
  }
  const double seconds = n / results.trace_fps;
  const int step = std::max(1, static_cast<int>(seconds / 6));
  for (int s = 0; s <= static_cast<int>(seconds); s += step)
    cv::putText(img, std::to_string(s) + " s",
                {cvRound(x(static_cast<size_t>(s * results.trace_fps))) - 12, h - bottom + 22},
                font, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  const std::map<std::string, cv::Scalar> colours = {{"lapar", {55, 127, 26}},
                                                     {"thesis", {120, 120, 120}},
                                                     {"csrt", {218, 105, 9}},
                                                     {"kcf", {0, 135, 191}}};
  int row = 0;
  for (const auto& [method, trace] : results.traces) {
    const cv::Scalar colour = colours.count(method) ? colours.at(method) : cv::Scalar(0, 0, 0);
    for (size_t k = 1; k < trace.size(); ++k)
      if (!std::isnan(trace[k]) && !std::isnan(trace[k - 1]))
        cv::line(img, {cvRound(x(k - 1)), cvRound(y(trace[k - 1]))},
                 {cvRound(x(k)), cvRound(y(trace[k]))}, colour, 1, cv::LINE_AA);
    cv::putText(img, method, {w - right + 12, top + 18 + 22 * row++}, font, 0.55, colour, 1,
                cv::LINE_AA);
  }
  if (!cv::imwrite(path, img)) throw Error(path + ": cannot write the plot");
}

// The lesson-render measure on a fresh copy of the tissue sequence (see eval_anchors_render.h).
void renderSequence(const std::string& group, const std::string& texture, const Args& args,
                    Results& results) {
  auto seq = makeWarpedSequence(tissueOptions(group, texture, tissueTexture(texture, args.data), args));
  RenderMeasureOptions options;
  options.lapar = args.render_with;
  options.work_dir = args.render_dir;
  options.log_failures = args.log_failures;
  const RenderScore s = measureLessonRender(*seq, options);
  results.render[group].merge(s);
  std::fprintf(stderr, "  %-26s render --lesson  shown at its place %6.2f%%  wrong %lld / %lld  "
               "(render %.0f s); lapar track %6.2f%%  wrong %lld\n", seq->name().c_str(),
               100 * s.rightRate(), static_cast<long long>(s.wrong),
               static_cast<long long>(s.counted), s.render_s, 100 * s.trackRightRate(),
               static_cast<long long>(s.track_wrong));
}

void printRenderTable(const Results& results, const std::vector<Group>& groups, std::FILE* out) {
  if (results.render.empty()) return;
  std::fprintf(out, "\n| group | lesson ring shown at its place | shown > 24 px off | "
               "`lapar track` within 24 px | tracking > 24 px off | anchor-frames |"
               "\n|---|---|---|---|---|---|\n");
  for (const auto& g : groups) {
    auto it = results.render.find(g.name);
    if (it == results.render.end()) continue;
    const RenderScore& r = it->second;
    std::fprintf(out, "| %s | %.2f %% | %.2f %% (%lld) | %.2f %% | %.2f %% (%lld) | %lld |\n",
                 g.name.c_str(), 100 * r.rightRate(), 100 * r.wrongRate(),
                 static_cast<long long>(r.wrong), 100 * r.trackRightRate(),
                 100 * r.trackWrongRate(), static_cast<long long>(r.track_wrong),
                 static_cast<long long>(r.counted));
  }
}

nlohmann::json renderRows(const Results& results, const std::string& label) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& [group, s] : results.render)
    rows.push_back({{"group", group + label}, {"method", "lapar render --lesson"},
                    {"anchor_frames", s.counted}, {"success_rate", s.rightRate()},
                    {"wrong_frames", s.wrong}, {"wrong_rate", s.wrongRate()},
                    {"frames", s.frames}, {"render_s", s.render_s},
                    {"track_success_rate", s.trackRightRate()},
                    {"track_wrong_frames", s.track_wrong},
                    {"track_wrong_rate", s.trackWrongRate()}});
  return rows;
}

int run(const Args& args, nlohmann::json& doc) {
  cv::setNumThreads(1);
  std::vector<TrackerMethod> methods;
  for (const auto& m : split(args.methods)) methods.push_back(parseTrackerMethod(m));
  std::vector<Group> groups;
  const auto wanted = split(args.groups);
  for (const auto& g : kGroups)
    if (args.groups == "all" || std::find(wanted.begin(), wanted.end(), g.name) != wanted.end())
      groups.push_back(g);
  int w = 0, h = 0;
  if (std::sscanf(args.size.c_str(), "%dx%d", &w, &h) != 2) throw UsageError("--size WxH");
  const cv::Size size(w, h);

  std::vector<std::pair<std::string, cv::Mat>> textures;
  auto needTextures = [&] {
    if (!textures.empty()) return;
    for (const auto& name : split(args.textures)) {
      if (name == "endovis") textures.emplace_back(name, endovisTexture(args.data));
      else if (name == "opencv") textures.emplace_back(name, opencvTexture(args.data));
      else if (name == "surgt") textures.emplace_back(name, surgtTexture(args.data));
      else throw UsageError("--textures: unknown texture " + name);
    }
  };
  Results results;
  for (const auto& g : groups) {
    std::fprintf(stderr, "== %s\n", g.name.c_str());
    if (g.name == "graf") {
      const std::string d = args.data + "/opencv-samples/";
      cv::FileStorage fs(d + "H1to3p.xml", cv::FileStorage::READ);
      cv::Mat hm;
      fs.getFirstTopLevelNode() >> hm;
      if (hm.empty()) throw Error(d + "H1to3p.xml: no matrix");
      auto seq = makeStillSequence("graf/graf1-graf3", "graf", readImage(d + "graf1.png"),
                                   readImage(d + "graf3.png"), cv::Matx33d(hm), 30, 50);
      runSequence(*seq, methods, false, false, args, results);
    } else if (g.name.rfind("synth-", 0) == 0) {
      if (args.synth_dir.empty()) {
        std::fprintf(stderr, "  skipped (no --synth-dir)\n");
        continue;
      }
      const std::string motion = g.name.substr(6);
      SynthOptions o;
      if (std::sscanf(args.synth_size.c_str(), "%dx%d", &o.width, &o.height) != 2)
        throw UsageError("--synth-size WxH");
      o.seconds = args.synth_seconds;
      o.motion = parseCameraMotion(motion);
      o.tools = 2;
      o.seed = 1;
      auto scene = std::make_shared<const SynthScene>(o);
      const std::string base = args.synth_dir + "/synth_" + motion;
      auto seq = makeSynthSequence(g.name + "/synth", g.name, base + ".mp4", base + ".csv", scene,
                                   args.anchors, args.radius * o.height / 1080.0 * 1.2);
      runSequence(*seq, methods, false, false, args, results);
    } else if (isTissueGroup(g.name)) {
      for (const auto& tname : split(args.textures)) {
        auto seq = makeWarpedSequence(
            tissueOptions(g.name, tname, tissueTexture(tname, args.data), args));
        runSequence(*seq, methods, false, false, args, results, g.counting);
        if (!args.render_with.empty()) renderSequence(g.name, tname, args, results);
      }
    } else {
      needTextures();
      for (const auto& [tname, texture] : textures) {
        auto seq = makeWarpedSequence(warpedOptions(g.name, tname, texture, args, size));
        const bool trace = g.name == args.plot_group && tname == "endovis";
        runSequence(*seq, methods, g.name == "drift60", trace, args, results);
      }
    }
  }
  printTable(results, methods, groups, stdout);
  printRenderTable(results, groups, stdout);
  if (!args.csv.empty()) writeCsv(results, methods, groups, args.label, args.csv);
  if (!args.json.empty()) {
    doc["rows"] = jsonRows(results, methods, groups, args.label);
    if (!results.render.empty()) doc["render_rows"] = renderRows(results, args.label);
    writeJsonFile(args.json, doc);
  }
  if (!args.plot.empty() && !results.traces.empty())
    writePlot(results, args.plot,
             "Anchor error (px, log scale): " + args.plot_group + ", EndoVis texture, " +
                 args.size + ", mean over the anchors with a position");
  return 0;
}

}  // namespace
}  // namespace lapar

int main(int argc, char** argv) {
  lapar::Args args;
  CLI::App app{"Accuracy of lapar's anchors against the thesis baseline, CSRT and KCF"};
  app.add_option("--data", args.data, "The shared data folder (default ../shared/data)");
  app.add_option("--synth-dir", args.synth_dir,
                 "Folder with synth_<motion>.mp4 / .csv from `lapar synth` (see eval_anchors.sh)");
  app.add_option("--synth-size", args.synth_size, "Size the synth videos were made at");
  app.add_option("--synth-seconds", args.synth_seconds, "Their duration");
  app.add_option("--groups", args.groups, "Comma-separated groups, or all");
  app.add_option("--methods", args.methods, "Comma-separated: lapar,thesis,csrt,kcf");
  app.add_option("--size", args.size, "Frame size of the warped sequences (default 1920x1080)");
  app.add_option("--seconds", args.seconds, "Length of each warped sequence (default 10)");
  app.add_option("--textures", args.textures,
                 "Textures of the warped sequences: endovis,opencv,surgt (default all three)");
  app.add_option("--anchors", args.anchors, "Anchors per sequence (default 4)");
  app.add_option("--radius", args.radius, "Anchor radius at 1080p (default 60)");
  app.add_option("--csv", args.csv, "Also write the scores as CSV");
  app.add_option("--label", args.label, "Appended to the group names in the CSV");
  app.add_option("--plot", args.plot, "Also plot error against time for --plot-group (PNG)");
  app.add_option("--plot-group", args.plot_group, "Group to plot (default drift60)");
  app.add_flag("--log-failures", args.log_failures,
               "Print every anchor-frame that counts against a method (stderr)");
  app.add_option("--dump-failures", args.dump_dir,
                 "With --log-failures: PNGs of the first of lapar's failing anchor-frames per "
                 "sequence (true region green, reported red) into this folder");
  app.add_option("--dump-frames", args.frames_dir,
                 "PNGs of every sequence's frames, 2 s apart, into this folder");
  app.add_option("--ablate", args.ablate,
                 "Turn these rules of lapar's tracker off: glare, relative-texture, "
                 "background-prediction, carry, carry-by-appearance, register-from-background, "
                 "keep-features "
                 "(comma-separated; label the rows with --label)");
  app.add_option("--render-with", args.render_with,
                 "Tissue groups: also render a lesson pinning a ring to each anchor with this "
                 "lapar executable (`render --lesson`) and find the rings in its output");
  app.add_option("--render-dir", args.render_dir,
                 "Where --render-with writes each sequence's video, lesson and output (default "
                 "eval_render)");
  app.add_option("--json", args.json, "Also write the scores and a run header as JSON");
  app.add_option("--commit", args.commit, "The source's commit, for --json's run header");
  CLI11_PARSE(app, argc, argv);
  lapar::setMediaLogLevel(lapar::MediaLogLevel::kError);  // no x264 statistics in the logs
  try {
    nlohmann::json doc = {{"program", "eval_anchors"},
                          {"run", lapar::runInfo(argc, argv, args.commit)}};
    return lapar::run(args, doc);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "eval_anchors: %s\n", e.what());
    return 1;
  }
}
