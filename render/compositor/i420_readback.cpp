#include "render/compositor/i420_readback.h"

#include <cstring>

#include "media/error.h"
#include "render/compositor/overlay_blend.h"
#include "render/gl/gl_check.h"

namespace lapar {
namespace {

const void* mapPackBuffer(const gl::Buffer& pbo, size_t bytes, int64_t index) {
  pbo.bind(GL_PIXEL_PACK_BUFFER);
  const void* mapped = glMapBufferRange(GL_PIXEL_PACK_BUFFER, 0, bytes, GL_MAP_READ_BIT);
  if (!mapped) {
    gl::checkGl("I420Readback: glMapBufferRange");
    throw Error("I420Readback: glMapBufferRange returned null for frame " + std::to_string(index));
  }
  return mapped;
}

void unmapPackBuffer() {
  glUnmapBuffer(GL_PIXEL_PACK_BUFFER);
  glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
}

}  // namespace

I420Readback::I420Readback(cv::Size size, YuvMatrix matrix, YuvRange range, int ring_size)
    : size_(size),
      matrix_(matrix),
      range_(range),
      bytes_(static_cast<size_t>(size.area()) * 3 / 2),
      pool_(static_cast<size_t>(size.area()) * 3 / 2, /*max_idle=*/4) {
  if (ring_size < 1) throw Error("I420Readback: ring size must be at least 1");
  const size_t luma = static_cast<size_t>(size.area());
  plane_offsets_[0] = 0;
  plane_offsets_[1] = luma;
  plane_offsets_[2] = luma + luma / 4;
  for (int i = 0; i < ring_size; ++i) {
    gl::Buffer pbo = gl::Buffer::create();
    pbo.setData(GL_PIXEL_PACK_BUFFER, bytes_, nullptr, GL_STREAM_READ);
    pbos_.push_back(std::move(pbo));
  }
  overlay_pbos_.resize(pbos_.size());  // made on first use: GPU-blended frames need none
  glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
}

std::optional<Frame> I420Readback::push(const Compositor& compositor, int64_t pts_us,
                                        int64_t index) {
  std::optional<Frame> done;
  if (pending_.size() == pbos_.size()) done = drain();
  const int slot = next_slot_;
  next_slot_ = (next_slot_ + 1) % static_cast<int>(pbos_.size());
  Pending pending{slot, pts_us, index, compositor.cpuComposite()};
  if (pending.cpu)
    readOverlayRects(compositor, *pending.cpu, slot);
  else
    readPlanes(compositor, slot);
  pending_.push_back(std::move(pending));
  if (!done && pending_.size() == pbos_.size() && pbos_.size() == 1) done = drain();
  return done;
}

void I420Readback::readPlanes(const Compositor& compositor, int slot) {
  pbos_[slot].bind(GL_PIXEL_PACK_BUFFER);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  for (int i = 0; i < 3; ++i) {
    const gl::Texture& plane = compositor.plane(i);
    compositor.planeFramebuffer(i).bind(GL_READ_FRAMEBUFFER);
    glReadPixels(0, 0, plane.width(), plane.height(), GL_RED, GL_UNSIGNED_BYTE,
                 reinterpret_cast<void*>(plane_offsets_[i]));
  }
  glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
}

// The overlay's rectangles, packed one after another (RGBA8 rows, no padding).
void I420Readback::readOverlayRects(const Compositor& compositor, const CpuComposite& cpu,
                                    int slot) {
  size_t bytes = 0;
  for (const cv::Rect& r : cpu.rects) bytes += static_cast<size_t>(r.area()) * 4;
  if (bytes == 0) return;
  gl::Buffer& pbo = overlay_pbos_[slot];
  if (!pbo) pbo = gl::Buffer::create();
  if (pbo.size() < bytes)
    pbo.setData(GL_PIXEL_PACK_BUFFER, bytes, nullptr, GL_STREAM_READ);
  else
    pbo.bind(GL_PIXEL_PACK_BUFFER);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  compositor.overlayFramebuffer().bind(GL_READ_FRAMEBUFFER);
  size_t offset = 0;
  for (const cv::Rect& r : cpu.rects) {
    glReadPixels(r.x, r.y, r.width, r.height, GL_RGBA, GL_UNSIGNED_BYTE,
                 reinterpret_cast<void*>(offset));
    offset += static_cast<size_t>(r.area()) * 4;
  }
  glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
}

std::optional<Frame> I420Readback::drain() {
  if (pending_.empty()) return std::nullopt;
  const Pending pending = std::move(pending_.front());
  pending_.pop_front();
  return mapSlot(pending);
}

Frame I420Readback::mapSlot(const Pending& pending) {
  Frame frame = pooledFrame(pending);
  if (pending.cpu) {
    const YuvPlanes& from = pending.cpu->background;
    from.y.copyTo(frame.yuv.y);  // into the pooled buffer: the sizes match
    from.u.copyTo(frame.yuv.u);
    from.v.copyTo(frame.yuv.v);
    blendOverlay(pending, frame);
    return frame;
  }
  const void* mapped = mapPackBuffer(pbos_[pending.slot], bytes_, pending.index);
  std::memcpy(frame.yuv.y.data, mapped, bytes_);  // the planes are contiguous in the buffer
  unmapPackBuffer();
  return frame;
}

void I420Readback::blendOverlay(const Pending& pending, Frame& frame) {
  const CpuComposite& cpu = *pending.cpu;
  if (cpu.rects.empty()) return;
  const gl::Buffer& pbo = overlay_pbos_[pending.slot];
  const auto* mapped = static_cast<const uint8_t*>(mapPackBuffer(pbo, pbo.size(), pending.index));
  size_t offset = 0;
  for (const cv::Rect& r : cpu.rects) {
    const cv::Mat patch(r.height, r.width, CV_8UC4, const_cast<uint8_t*>(mapped + offset));
    blendOverlayIntoI420(patch, r.tl(), cpu.rgb_to_yuv, frame.yuv);
    offset += static_cast<size_t>(r.area()) * 4;
  }
  unmapPackBuffer();
}

// A frame whose planes view one pooled buffer (Y, U, V back to back).
Frame I420Readback::pooledFrame(const Pending& pending) {
  auto buffer = pool_.acquire();
  Frame frame;
  frame.pts_us = pending.pts_us;
  frame.index = pending.index;
  uint8_t* base = buffer->data();
  const int cw = size_.width / 2, ch = size_.height / 2;
  frame.yuv.y = cv::Mat(size_, CV_8UC1, base + plane_offsets_[0]);
  frame.yuv.u = cv::Mat(ch, cw, CV_8UC1, base + plane_offsets_[1]);
  frame.yuv.v = cv::Mat(ch, cw, CV_8UC1, base + plane_offsets_[2]);
  frame.yuv.matrix = matrix_;
  frame.yuv.range = range_;
  frame.yuv.owner = buffer;
  return frame;
}

}  // namespace lapar
