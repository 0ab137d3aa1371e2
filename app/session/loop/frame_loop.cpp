#include "app/session/loop/frame_loop.h"

#include "app/session/loop/progress.h"
#include "render/gl/glfw_window.h"

#include <epoxy/gl.h>

namespace lapar {

void finishStage(const StageProfiler* profiler) {
  if (profiler != nullptr) glFinish();
}

std::optional<Frame> DecodedFeed::next() {
  std::optional<Frame> frame = decode_.next();
  if (!frame) return frame;
  if (first_pts_ < 0) first_pts_ = frame->pts_us;
  frame->pts_us -= first_pts_;
  return frame;
}

const gl::Texture* FrameScene::paint(Compositor& compositor, const ShownFrame& shown,
                                     StageProfiler* profiler) {
  compositor.beginFrame(*shown.frame);
  {
    ScopedStage s(profiler, Stage::kUpload);
    compositor.uploadBackground();
    finishStage(profiler);
  }
  {
    ScopedStage s(profiler, Stage::kDraw);
    compositor.draw(shown.list);
    finishStage(profiler);
  }
  return nullptr;
}

FrameLoop::FrameLoop(const CompositorOptions& options, const FrameLoopOutputs& outputs)
    : compositor_(options), window_(outputs.window), profiler_(outputs.profiler) {
  if (outputs.sink == nullptr) return;
  readback_.emplace(cv::Size(options.width, options.height), options.output_matrix,
                    options.output_range);
  encode_ = std::make_unique<EncodeThread>(*outputs.sink, profiler_);
}

FrameLoop::~FrameLoop() = default;

int64_t FrameLoop::run(FrameFeed& feed, FrameScene& scene, ProgressReporter* progress) {
  int64_t count = 0;
  while (!g_interrupted.load()) {
    std::optional<Frame> frame = feed.next();
    if (!frame) break;
    frame->index = count;
    const WindowInput input = pollWindow();
    ShownFrame shown;
    {
      ScopedStage s(profiler_, Stage::kTrack);
      shown = scene.prepare(*frame, input);
    }
    const gl::Texture* picture = scene.paint(compositor_, shown, profiler_);
    emit(shown.frame->pts_us, count, picture);
    ++count;
    if (progress != nullptr) progress->update(count);
    if (shown.last) break;
  }
  return count;
}

WindowInput FrameLoop::pollWindow() {
  return window_ != nullptr ? pollWindowInput(*window_) : WindowInput{};
}

void FrameLoop::emit(int64_t pts_us, int64_t index, const gl::Texture* picture) {
  if (encode_) {
    {
      ScopedStage s(profiler_, Stage::kConvert);
      if (picture != nullptr)
        compositor_.composeI420(*picture);
      else
        compositor_.composeI420();
      finishStage(profiler_);
    }
    std::optional<Frame> done;
    {
      ScopedStage s(profiler_, Stage::kReadback);
      done = readback_->push(compositor_, pts_us, index);
    }
    if (done) encode_->push(std::move(*done));
  }
  if (window_ != nullptr) showInWindow(compositor_, *window_);
}

void FrameLoop::finish() {
  if (!encode_) return;
  while (auto done = readback_->drain()) encode_->push(std::move(*done));
  encode_->finish();
}

}  // namespace lapar
