// `lapar synth`: renders the synthetic box-trainer scene to a video with exact ground truth.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <optional>
#include <ostream>

#include <opencv2/core/persistence.hpp>
#include <opencv2/imgproc.hpp>

#include "app/cli/cli_util.h"
#include "app/cli/commands.h"
#include "app/session/loop/frame_loop.h"
#include "app/session/loop/pipeline.h"
#include "app/session/loop/progress.h"
#include "app/synth/endoscope_look.h"
#include "app/synth/synth_scene.h"
#include "media/error.h"
#include "media/ffmpeg/image_io.h"
#include "media/ffmpeg/video_writer.h"
#include "render/gl/gl_context.h"

namespace lapar {
namespace {

struct SynthArgs {
  std::string output, truth, size = "1280x720", motion = "mixed", reference, camera;
  std::string codec = "x264", preset = "medium";
  double seconds = 10.0, fps = 30.0, distortion = 0.0, noise = 2.0, vignetting = 0.45;
  double specular = 1.0;
  int tools = 2, crf = 18;
  uint64_t seed = 1;
  bool no_blur = false;
};

SynthOptions sceneOptions(const SynthArgs& args) {
  SynthOptions o;
  const cv::Size size = parseSize("--size", args.size);
  o.width = size.width;
  o.height = size.height;
  o.seconds = args.seconds;
  if (!(args.fps > 0 && args.fps <= 240)) throw UsageError("--fps must be in (0, 240]");
  o.frame_rate = std::abs(args.fps - std::round(args.fps)) < 1e-9
                     ? Rational{static_cast<int>(std::lround(args.fps)), 1}
                     : Rational{static_cast<int>(std::lround(args.fps * 1001)), 1001};
  o.seed = args.seed;
  o.motion = parseCameraMotion(args.motion);
  o.tools = args.tools;
  o.distortion_k1 = args.distortion;
  o.noise_sigma = args.noise;
  o.vignetting = args.vignetting;
  o.specular = args.specular;
  o.motion_blur = !args.no_blur;
  return o;
}

void writeCameraFile(const std::string& path, const SynthScene& scene) {
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  if (!fs.isOpened()) throw Error("--camera " + path + ": cannot write the file");
  fs << "image_width" << scene.options().width << "image_height" << scene.options().height;
  fs << "camera_matrix" << cv::Mat(scene.cameraMatrix());
  fs << "distortion_coefficients" << cv::Mat(cv::Matx<double, 1, 5>(
                                         scene.options().distortion_k1, 0, 0, 0, 0));
}

PlateView plateView(const SynthScene& scene, const SceneSample& sample) {
  PlateView view;
  view.frame_to_plate_uv = scene.plateUvToFrame(sample.camera).inv();
  view.plate_normal_camera = sample.camera.rotation * cv::Vec3d(0, 0, -1);
  return view;
}

EndoscopeLookParams lookParams(const SynthScene& scene, const CompositorOptions& co) {
  const SynthOptions& o = scene.options();
  EndoscopeLookParams lp;
  lp.camera_matrix = scene.cameraMatrix();
  lp.distortion_k1 = o.distortion_k1;
  lp.render_scale = scene.renderScale();
  lp.vignetting = o.vignetting;
  lp.noise_sigma = o.noise_sigma;
  lp.specular = o.specular;
  lp.seed = o.seed;
  lp.floor = co.letterbox;
  lp.glint_mask = makeGlintMask(scene.plate(), o.seed);
  return lp;
}

CompositorOptions synthCompositor(cv::Size size) {
  CompositorOptions co;
  co.width = size.width;
  co.height = size.height;
  co.letterbox = {0.09f, 0.08f, 0.08f, 1};  // the trainer box's dark floor
  co.output_matrix = defaultMatrixForHeight(size.height);
  return co;
}

WriterOptions synthWriter(const SynthArgs& args, const SynthOptions& o,
                          const CompositorOptions& co) {
  WriterOptions wo;
  wo.width = o.width;
  wo.height = o.height;
  wo.frame_rate = o.frame_rate;
  wo.codec = parseVideoCodec(args.codec);
  wo.crf = args.crf;
  wo.preset = args.preset;
  wo.matrix = co.output_matrix;
  return wo;
}

// The scene's frames, each drawn in several exposures (motion blur) through the endoscope's
// look; every frame's truth goes to the CSV as it is drawn.
class SynthFrames : public FrameFeed, public FrameScene {
 public:
  SynthFrames(const SynthScene& scene, EndoscopeLook& look, std::ostream& truth)
      : scene_(scene), look_(look), truth_(truth) {}

  std::optional<Frame> next() override {
    if (next_ >= scene_.frameCount()) return std::nullopt;
    Frame frame;
    frame.pts_us = static_cast<int64_t>(std::llround(scene_.frameTime(next_) * 1e6));
    frame.index = next_++;
    return frame;
  }

  ShownFrame prepare(Frame& frame, const WindowInput&) override {
    truth_ << truthCsvRow(scene_.truth(frame.index));
    return {&frame, {}, false};
  }

  const gl::Texture* paint(Compositor& compositor, const ShownFrame& shown,
                           StageProfiler*) override {
    const cv::Size size(scene_.options().width, scene_.options().height);
    const std::vector<double> times = scene_.exposureTimes(shown.frame->index);
    look_.beginExposures(static_cast<int>(times.size()));
    for (const double t : times) {
      // The plate gets its glints first, so instruments drawn over it stay dry.
      const SceneSample sample = scene_.sample(t);
      compositor.beginFrame(size);
      compositor.draw(scene_.plateDrawList(sample));
      const gl::Texture& wet = look_.addSpecular(compositor.overlay(), plateView(scene_, sample));
      compositor.beginFrame(wet);
      compositor.draw(scene_.toolDrawList(sample));
      look_.addExposure(wet, compositor.overlay());
    }
    return &look_.finish(shown.frame->index);
  }

 private:
  const SynthScene& scene_;
  EndoscopeLook& look_;
  std::ostream& truth_;
  int64_t next_ = 0;
};

void writeTruthHeader(std::ostream& truth, const SynthScene& scene) {
  std::vector<std::string> tool_ids;
  for (const ToolPose& t : scene.sample(0).tools) tool_ids.push_back(t.id);
  truth << truthCsvHeader(tool_ids);
}

void writeReference(const std::string& path, const SynthScene& scene) {
  cv::Mat bgr;
  cv::cvtColor(scene.plateImage().rgba, bgr, cv::COLOR_RGBA2BGR);
  writePng(path, bgr);
}

int runSynth(const SynthArgs& args) {
  installInterruptHandler();
  const SynthScene scene(sceneOptions(args));
  const SynthOptions& o = scene.options();
  const cv::Size size(o.width, o.height);
  std::ofstream truth(args.truth);
  if (!truth) throw Error("--truth " + args.truth + ": cannot write the file");
  writeTruthHeader(truth, scene);
  if (!args.reference.empty()) writeReference(args.reference, scene);
  if (!args.camera.empty()) writeCameraFile(args.camera, scene);

  auto context = createHeadlessContext();
  const CompositorOptions co = synthCompositor(size);
  auto writer = VideoWriter::open(args.output, synthWriter(args, o, co));
  FrameLoop loop(co, {writer.get(), nullptr, nullptr});
  EndoscopeLook look(size.width, size.height, lookParams(scene, co));
  SynthFrames frames(scene, look, truth);
  ProgressReporter progress("synth", scene.frameCount());
  const int64_t made = loop.run(frames, frames, &progress);
  loop.finish();
  truth.close();
  if (!truth) throw Error("--truth " + args.truth + ": write failed");
  progress.finish(made);
  std::fprintf(stderr, "wrote %lld frames to %s, ground truth to %s\n",
               static_cast<long long>(made), args.output.c_str(), args.truth.c_str());
  return g_interrupted.load() ? 130 : 0;
}

}  // namespace

CommandRunner addSynthCommand(CLI::App& app) {
  auto args = std::make_shared<SynthArgs>();
  CLI::App* cmd = app.add_subcommand(
      "synth", "Render the synthetic box-trainer scene with exact ground truth");
  cmd->add_option("--output,-o", args->output, "Output video")->required();
  cmd->add_option("--truth", args->truth,
                  "Ground-truth CSV: per frame the plate-to-frame homography and each tip")
      ->required();
  cmd->add_option("--seconds", args->seconds, "Duration (default 10)");
  cmd->add_option("--size", args->size, "Frame size WxH (default 1280x720)");
  cmd->add_option("--fps", args->fps, "Frame rate (default 30)");
  cmd->add_option("--seed", args->seed, "Random seed for texture and motion (default 1)");
  cmd->add_option("--motion", args->motion,
                  "Camera motion: pan, tilt, diagonal, zoom, roll, shake or mixed (default)");
  cmd->add_option("--tools", args->tools, "Instruments in view: 0, 1 or 2 (default 2)");
  cmd->add_option("--distortion", args->distortion,
                  "Radial lens distortion k1 (default 0; truth homographies are undistorted)");
  cmd->add_option("--noise", args->noise, "Sensor noise sigma in 8-bit levels (default 2)");
  cmd->add_option("--vignetting", args->vignetting, "Corner darkening 0..1 (default 0.45)");
  cmd->add_option("--specular", args->specular, "Glint strength, 0 = none (default 1)");
  cmd->add_flag("--no-blur", args->no_blur, "No motion blur");
  cmd->add_option("--reference", args->reference, "Also write the plate's reference image (PNG)");
  cmd->add_option("--camera", args->camera, "Also write the camera intrinsics (OpenCV YAML)");
  cmd->add_option("--codec", args->codec, "x264 (default), x265, mpeg4 or ffv1");
  cmd->add_option("--crf", args->crf, "Quality for x264/x265 (default 18)");
  cmd->add_option("--preset", args->preset, "x264/x265 preset (default medium)");
  return [args] { return runSynth(*args); };
}

}  // namespace lapar
