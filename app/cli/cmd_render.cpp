// `lapar render`: decode a video, draw overlays over it with the compositor, encode the result.
// Threads: decode -> (bounded queue) -> GL on the main thread -> (bounded queue) -> encode.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "app/cli/anchor_overlays.h"
#include "app/cli/cli_util.h"
#include "app/cli/commands.h"
#include "app/session/lesson_session.h"
#include "app/session/loop/frame_loop.h"
#include "app/session/loop/pipeline.h"
#include "app/session/loop/progress.h"
#include "app/session/loop/stage_profiler.h"
#include "app/session/loop/window_keys.h"
#include "app/session/overlay_clip.h"
#include "media/error.h"
#include "media/ffmpeg/video_reader.h"
#include "media/ffmpeg/video_writer.h"
#include "media/stereo_source.h"
#include "render/gl/gl_context.h"
#include "render/gl/glfw_window.h"

namespace lapar {
namespace {

// A lesson's keys for one frame: the scripted ones (--keys), then those pressed in the window.
std::vector<std::string> lessonKeys(std::vector<std::string> scripted,
                                    const std::vector<std::string>& pressed) {
  scripted.insert(scripted.end(), pressed.begin(), pressed.end());
  return scripted;
}

struct RenderArgs {
  std::string input, output, size, codec = "x264", preset = "medium";
  int crf = 20;
  std::string overlay, at, text, lesson, keys;
  double start_s = 0.0;
  int64_t frames = -1;
  bool profile = false, window = false, fragmented = false, overlay_border = false;
  AnchorOverlayOptions anchors;
  LessonDepth depth;
};

// The DrawList of `lapar render --overlay/--text`: a screen-fixed picture-in-picture and a
// caption, in input-frame pixels.
class SimpleOverlays {
 public:
  // `pinned`: the overlay is attached to an anchor (AnchorOverlays draws it), not screen-fixed.
  SimpleOverlays(const RenderArgs& args, cv::Size frame, bool pinned) : frame_(frame) {
    if (!args.overlay.empty() && !pinned) {
      clip_ = OverlayClip::open(args.overlay);
      at_ = args.at.empty() ? defaultPlacement(clip_->size()) : parseRect("--at", args.at);
    } else if (!args.at.empty() && args.overlay.empty()) {
      throw UsageError("--at needs --overlay");
    }
    text_ = args.text;
    border_ = args.overlay_border;
  }

  DrawList at(int64_t t_us) {
    DrawList list;
    list.pts_us = t_us;
    if (clip_) {
      QuadItem quad;
      quad.image = clip_->at(t_us);
      quad.corners = pixelRectCorners(at_.x, at_.y, at_.width, at_.height);
      list.items.push_back(std::move(quad));
    }
    if (clip_ && border_) {
      const auto c = pixelRectCorners(at_.x, at_.y, at_.width, at_.height);
      PolylineItem border;
      border.points.assign(c.begin(), c.end());
      border.closed = true;
      border.color = {1, 1, 1, 0.85f};
      border.width_px = std::max(1.5f, frame_.height / 360.0f);
      list.items.push_back(std::move(border));
    }
    if (!text_.empty()) {
      TextItem caption;
      caption.utf8 = text_;
      caption.size_px = std::max(12.0f, frame_.height * 0.042f);
      caption.align = TextAlign::kCenter;
      caption.position = {frame_.width / 2.0f, frame_.height - caption.size_px * 2.6f};
      caption.color = {1, 1, 1, 1};
      caption.background = {0.05f, 0.07f, 0.1f, 0.62f};
      caption.padding_px = caption.size_px * 0.45f;
      list.items.push_back(std::move(caption));
    }
    return list;
  }

 private:
  // Top-right, 30 % of the frame's width, aspect kept.
  cv::Rect defaultPlacement(cv::Size clip) const {
    const int w = std::max(2, frame_.width * 3 / 10);
    const int h = std::max(2, clip.height * w / std::max(1, clip.width));
    const int margin = frame_.height / 30;
    return {frame_.width - w - margin, margin, w, h};
  }

  cv::Size frame_;
  std::unique_ptr<OverlayClip> clip_;
  cv::Rect at_;
  std::string text_;
  bool border_ = false;
};

WriterOptions writerOptions(const RenderArgs& args, const StreamInfo& in, cv::Size size) {
  WriterOptions w;
  w.width = size.width;
  w.height = size.height;
  w.frame_rate = in.frame_rate.valid() ? in.frame_rate : Rational{30, 1};
  w.codec = parseVideoCodec(args.codec);
  // Keep the input's time base (exact timestamps, variable frame rates) where the codec can
  // carry it: MPEG-4 Part 2 allows at most 65535 ticks per second.
  if (in.time_base.valid() && (w.codec != VideoCodec::kMpeg4 || in.time_base.den <= 65535))
    w.time_base = in.time_base;
  w.crf = args.crf;
  w.preset = args.preset;
  w.fragmented = args.fragmented;
  w.matrix = in.matrix;
  w.range = in.range;
  return w;
}

cv::Size outputSize(const RenderArgs& args, const StreamInfo& in) {
  if (!args.size.empty()) return parseSize("--size", args.size);
  // Even dimensions for 4:2:0.
  return {in.width & ~1, in.height & ~1};
}

// `--lesson DIR` plays a lesson instead of --overlay/--text/--anchor.
std::unique_ptr<LessonSession> startLesson(const RenderArgs& args, cv::Size frame) {
  if (args.lesson.empty() && (!args.depth.calibration.empty() || args.depth.marker_width_mm != 0 ||
                              !args.depth.stereo.empty()))
    throw UsageError(
        "--calibration, --marker-width-mm and --stereo measure a lesson's tips: they "
        "need --lesson (`lapar track --calibration` exports tips alone)");
  if (args.lesson.empty()) return nullptr;
  if (!args.overlay.empty() || !args.text.empty() || !args.anchors.anchors.empty())
    throw UsageError("--lesson brings its own overlays and anchors: drop --overlay, --text "
                     "and --anchor");
  return std::make_unique<LessonSession>(args.lesson, frame, lessonOutputsBeside(args.output),
                                         parseTrackerMethod(args.anchors.method), args.depth);
}

// What `lapar render` puts over each frame: a lesson, or --overlay/--text, and --anchor's
// pinned overlays. A side-by-side stereo input shows its left view; the right one only
// measures.
class RenderScene : public FrameScene {
 public:
  RenderScene(const RenderArgs& args, const StreamInfo& in)
      : anchors_(args.anchors, args.overlay, args.at, {in.width, in.height}),
        overlays_(args, {in.width, in.height}, anchors_.attached()),
        lesson_(startLesson(args, {in.width, in.height})),
        keys_(args.keys),
        stereo_(!args.depth.stereo.empty()) {
    if (!args.keys.empty() && !lesson_) throw UsageError("--keys needs --lesson");
  }

  ShownFrame prepare(Frame& frame, const WindowInput& input) override {
    const bool q = std::find(input.keys.begin(), input.keys.end(), "q") != input.keys.end();
    if (input.quit || (q && !lesson_)) g_interrupted.store(true);  // with a lesson q is its key
    if (stereo_) views_ = splitSideBySide(frame);
    Frame& shown = stereo_ ? views_->left : frame;
    ShownFrame out{&shown, {}, false};
    out.list = lesson_ ? lesson_->frame(shown, lessonKeys(keys_.due(frame.pts_us), input.keys),
                                        stereo_ ? &views_->right : nullptr)
                       : overlays_.at(frame.pts_us);
    if (anchors_.enabled()) {
      // Tracking runs on this thread: it needs the frame before anything is drawn.
      DrawList pinned = anchors_.items(shown);
      out.list.items.insert(out.list.items.begin(), std::make_move_iterator(pinned.items.begin()),
                            std::make_move_iterator(pinned.items.end()));
    }
    return out;
  }

  LessonSession* lesson() { return lesson_.get(); }

 private:
  AnchorOverlays anchors_;
  SimpleOverlays overlays_;
  std::unique_ptr<LessonSession> lesson_;
  ScriptedKeys keys_;
  const bool stereo_;
  std::optional<StereoFrame> views_;
};

std::unique_ptr<FrameSource> openRenderInput(const RenderArgs& args) {
  SourceOptions source_options;
  source_options.want_image = false;  // a lesson tracks on images it makes from the planes
  source_options.want_yuv = true;
  auto reader = openFrameSource(args.input, source_options);
  if (args.start_s > 0) {
    auto* video = dynamic_cast<VideoReader*>(reader.get());
    if (!video) throw UsageError("--start needs a video file input, not " + args.input);
    video->seek(static_cast<int64_t>(args.start_s * 1e6));
  }
  return reader;
}

std::unique_ptr<GlfwWindow> openRenderWindow(const RenderArgs& args, cv::Size size) {
  WindowOptions wo;
  wo.title = "lapar render: " + std::filesystem::path(args.output).filename().string();
  wo.width = std::min(size.width, 1280);
  wo.height = wo.width * size.height / size.width;
  wo.vsync = false;
  return GlfwWindow::open(wo);
}

CompositorOptions renderCompositor(const RenderArgs& args, const StreamInfo& in, cv::Size size) {
  CompositorOptions co;
  co.width = size.width;
  co.height = size.height;
  co.output_matrix = in.matrix;
  co.output_range = in.range;
  co.rgba_output = args.window;
  co.blend_on_cpu = true;  // two copies of the video through GL cost more than the blend
  return co;
}

void printProfile(const StageProfiler& profiler, const CompositorStats& cs, int64_t frames,
                  double wall_s) {
  std::fprintf(stderr,
               "%s(glFinish after each GL stage while profiling)\n"
               "compositor: %lld of %lld frames on the I420 fast path, %.0f overlay px blended "
               "per frame\n",
               profiler.report(frames, wall_s).c_str(), static_cast<long long>(cs.fast_path_frames),
               static_cast<long long>(cs.frames),
               cs.frames > 0 ? static_cast<double>(cs.blended_px) / cs.frames : 0.0);
}

int runRender(const RenderArgs& args) {
  installInterruptHandler();
  if (args.crf < 0 || args.crf > 51) throw UsageError("--crf must be 0..51");
  auto reader = openRenderInput(args);
  const StreamInfo in = shownView(reader->info(), !args.depth.stereo.empty());
  const cv::Size size = outputSize(args, in);
  RenderScene scene(args, in);
  std::unique_ptr<GlfwWindow> window = args.window ? openRenderWindow(args, size) : nullptr;
  std::unique_ptr<GlContext> headless = args.window ? nullptr : createHeadlessContext();
  auto writer = VideoWriter::open(args.output, writerOptions(args, in, size));
  StageProfiler profiler;
  StageProfiler* prof = args.profile ? &profiler : nullptr;
  FrameLoop loop(renderCompositor(args, in, size), {writer.get(), window.get(), prof});

  ProgressReporter progress("render", args.frames >= 0 ? args.frames : in.frame_count);
  const auto started = std::chrono::steady_clock::now();
  DecodeThread decode(*reader, prof, args.frames);
  DecodedFeed feed(decode);
  const int64_t count = loop.run(feed, scene, &progress);
  loop.finish();
  decode.finish();
  if (scene.lesson()) scene.lesson()->writeOutputs();
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  progress.finish(count);
  warnAboutDecoding(args.input, reader->stats());
  if (args.profile) printProfile(profiler, loop.compositor().stats(), count, wall_s);
  if (g_interrupted.load()) {
    std::fprintf(stderr, "interrupted: %s holds the %lld frames rendered so far\n",
                 args.output.c_str(), static_cast<long long>(loop.framesWritten()));
    return 130;
  }
  std::fprintf(stderr, "wrote %lld frames to %s (%.1f fps)\n",
               static_cast<long long>(loop.framesWritten()), args.output.c_str(),
               wall_s > 0 ? count / wall_s : 0.0);
  return 0;
}

}  // namespace

CommandRunner addRenderCommand(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand("render", "Draw overlays over a video and encode the result");
  cmd->add_option("--input,-i", args->input,
                  "Input: a video (any format FFmpeg reads), an image sequence (frames/%04d.png "
                  "or a folder of PNG/JPEG) or a V4L2 camera (/dev/videoN)")
      ->required();
  cmd->add_option("--output,-o", args->output,
                  "Output file: .mp4 .mkv .mov .avi, or .png / pattern_%04d.png for images")
      ->required();
  cmd->add_option("--size", args->size, "Output size WxH (default: the input's); the video is "
                                        "fitted with its aspect ratio kept");
  cmd->add_option("--codec", args->codec, "x264 (default), x265, mpeg4 or ffv1 (lossless)");
  cmd->add_option("--crf", args->crf, "Quality for x264/x265, 0-51 (default 20)");
  cmd->add_option("--preset", args->preset, "x264/x265 preset (default medium)");
  cmd->add_option("--overlay", args->overlay, "Picture-in-picture: an image or a video (looped)");
  cmd->add_option("--at", args->at, "Where the overlay goes: x,y,w,h in input pixels "
                                    "(default: top right, 30% of the width)");
  cmd->add_flag("--overlay-border", args->overlay_border, "Draw a thin white frame around it");
  cmd->add_option("--text", args->text, "A caption at the bottom (UTF-8)");
  cmd->add_option("--lesson", args->lesson,
                  "Play a lesson folder (lesson.json) over the input; writes OUT_tips.csv, "
                  "OUT_metrics.json and OUT_report.html beside the output");
  cmd->add_option("--keys", args->keys,
                  "With --lesson: key presses at output times, e.g. 2.5=space,6=right");
  addLessonDepthOptions(cmd, args->depth);
  cmd->add_option("--start", args->start_s, "Start at this time of the input, in seconds");
  cmd->add_option("--frames", args->frames, "Render at most this many frames");
  addAnchorOverlayOptions(cmd, args->anchors);
  cmd->add_flag("--fragmented", args->fragmented,
                "Write fragmented MP4/MOV: a crash still leaves a playable file");
  cmd->add_flag("--window", args->window, "Show the frames in a window while exporting");
  cmd->add_flag("--profile", args->profile,
                "Print time per stage (decode, upload, draw, convert, readback, encode)");
  return [args] { return runRender(*args); };
}

}  // namespace lapar
