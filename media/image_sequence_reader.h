#pragma once
// ImageSequenceReader: frames from a printf pattern (shots/img_%04d.png) or from every PNG/JPEG
// in a folder (sorted by name), at a given frame rate (pts_us = index / rate).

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
  ImageSequenceReader(std::vector<std::filesystem::path> files, const SourceOptions& options);
  std::vector<std::filesystem::path> files_;
  SourceOptions options_;
  StreamInfo info_;
  size_t next_ = 0;
};

}  // namespace lapar
