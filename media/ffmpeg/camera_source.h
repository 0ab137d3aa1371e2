#pragma once
// CameraSource: live frames from a V4L2 camera (/dev/videoN) through libavdevice, decoded by
// the same loop as VideoReader (MJPEG, YUYV, ... to BGR / RGBA images and I420 planes).
// Timestamps are relative to the first captured frame and strictly increase. Live: pipelines
// drop stale frames. read() throws if no frame arrives within 5 s or the device goes away.
// Does NOT list devices or their modes (use `v4l2-ctl --list-formats-ext`).

#include <memory>
#include <string>

#include "media/frame_source.h"

namespace lapar {

struct CameraOptions {
  int width = 0;  // 0 = the device's default
  int height = 0;
  Rational frame_rate{};     // 0 = the device's default
  std::string input_format;  // e.g. "mjpeg", "yuyv422"; empty = default
};

class CameraSource final : public FrameSource {
 public:
  // Throws lapar::Error naming the device: missing, not a capture device, busy, permission.
  static std::unique_ptr<CameraSource> open(const std::string& device,
                                            const SourceOptions& options = {},
                                            const CameraOptions& camera = {});
  ~CameraSource() override;
  std::optional<Frame> read() override;
  const StreamInfo& info() const override;
  DecodeStats stats() const override;
  bool live() const override { return true; }

 private:
  struct Impl;
  explicit CameraSource(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace lapar
