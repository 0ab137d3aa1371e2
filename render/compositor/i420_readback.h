#pragma once
// I420Readback: reads the compositor's Y, U and V planes back to the CPU through a ring of
// pixel-pack buffers, so frame N renders while frame N-1 is mapped (OBS's staging ring). The
// result is a Frame whose YuvPlanes view one pooled buffer: the encoder takes it as is.
// When the compositor leaves the blend to the CPU (CompositorOptions::blend_on_cpu), only the
// overlay's dirty rectangles are read back, and blended into a copy of the frame's planes.
//
// Expected usage (GL thread):
//   if (auto done = readback.push(compositor, frame.pts_us, frame.index)) encode(*done);
//   ...at the end: while (auto done = readback.drain()) encode(*done);

#include <deque>
#include <optional>

#include "media/buffer_pool.h"
#include "media/frame.h"
#include "render/compositor/compositor.h"
#include "render/gl/gl_objects.h"

namespace lapar {

class I420Readback {
 public:
  I420Readback(cv::Size size, YuvMatrix matrix, YuvRange range, int ring_size = 2);

  // Starts reading the compositor's current planes. Once ring_size frames are in flight, each
  // push first maps and returns the oldest of them.
  std::optional<Frame> push(const Compositor& compositor, int64_t pts_us, int64_t index);
  // The oldest frame still in flight, or nullopt when none is.
  std::optional<Frame> drain();

 private:
  struct Pending {
    int slot;
    int64_t pts_us;
    int64_t index;
    std::optional<CpuComposite> cpu;  // set: the slot's overlay buffer holds cpu->rects
  };
  void readPlanes(const Compositor& compositor, int slot);
  void readOverlayRects(const Compositor& compositor, const CpuComposite& cpu, int slot);
  Frame mapSlot(const Pending& pending);
  Frame pooledFrame(const Pending& pending);
  void blendOverlay(const Pending& pending, Frame& frame);

  cv::Size size_;
  YuvMatrix matrix_;
  YuvRange range_;
  size_t plane_offsets_[3];
  size_t bytes_;
  std::vector<gl::Buffer> pbos_;
  std::vector<gl::Buffer> overlay_pbos_;  // per slot, grown to the largest dirty area read
  std::deque<Pending> pending_;
  int next_slot_ = 0;
  BufferPool pool_;
};

}  // namespace lapar
