#include "render/i420_readback.h"

#include <cstring>

#include "media/error.h"
#include "render/gl_check.h"

namespace lapar {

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
  glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
}

std::optional<Frame> I420Readback::push(const Compositor& compositor, int64_t pts_us,
                                        int64_t index) {
  std::optional<Frame> done;
  if (pending_.size() == pbos_.size()) done = drain();
  const int slot = next_slot_;
  next_slot_ = (next_slot_ + 1) % static_cast<int>(pbos_.size());
  pbos_[slot].bind(GL_PIXEL_PACK_BUFFER);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  for (int i = 0; i < 3; ++i) {
    const gl::Texture& plane = compositor.plane(i);
    compositor.planeFramebuffer(i).bind(GL_READ_FRAMEBUFFER);
    glReadPixels(0, 0, plane.width(), plane.height(), GL_RED, GL_UNSIGNED_BYTE,
                 reinterpret_cast<void*>(plane_offsets_[i]));
  }
  glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
  pending_.push_back({slot, pts_us, index});
  if (!done && pending_.size() == pbos_.size() && pbos_.size() == 1) done = drain();
  return done;
}

std::optional<Frame> I420Readback::drain() {
  if (pending_.empty()) return std::nullopt;
  const Pending pending = pending_.front();
  pending_.pop_front();
  return mapSlot(pending);
}

Frame I420Readback::mapSlot(const Pending& pending) {
  pbos_[pending.slot].bind(GL_PIXEL_PACK_BUFFER);
  const void* mapped = glMapBufferRange(GL_PIXEL_PACK_BUFFER, 0, bytes_, GL_MAP_READ_BIT);
  if (!mapped) {
    gl::checkGl("I420Readback: glMapBufferRange");
    throw Error("I420Readback: glMapBufferRange returned null for frame " +
                std::to_string(pending.index));
  }
  auto buffer = pool_.acquire();
  std::memcpy(buffer->data(), mapped, bytes_);
  glUnmapBuffer(GL_PIXEL_PACK_BUFFER);
  glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);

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
