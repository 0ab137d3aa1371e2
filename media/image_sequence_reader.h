#pragma once
// ImageSequenceReader: frames from a printf pattern (shots/img_%04d.png) or from every PNG/JPEG
// in a folder (sorted by name), at a given frame rate (pts_us = index / rate, default 30 fps).
// A pattern takes every file it matches in numeric order: the start number (0, 1, 7, ...) is the
// first one there and gaps are skipped. Images decode with FFmpeg (media/ffmpeg/image_io.h); I420 comes from OpenCV's
// BGR -> I420, which is BT.601 limited range (tagged so). Reads one image per read(): it does NOT
// prefetch.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "media/frame_source.h"

namespace lapar {

class ImageSequenceReader final : public FrameSource {
 public:
  // Throws lapar::Error when the pattern matches no file, the folder has no images, or an image
  // cannot be decoded (naming the file), or sizes differ between images.
  static std::unique_ptr<ImageSequenceReader> open(const std::string& pattern_or_folder,
                                                   const SourceOptions& options = {});
  std::optional<Frame> read() override;
  const StreamInfo& info() const override;

 private:
  ImageSequenceReader(const std::string& spec, std::vector<std::filesystem::path> files,
                      const SourceOptions& options);
  std::vector<std::filesystem::path> files_;
  SourceOptions options_;
  StreamInfo info_;
  size_t next_ = 0;
};

}  // namespace lapar
