#include "media/ffmpeg/image_io.h"

#include "media/error.h"
#include "media/ffmpeg/video_reader.h"
#include "media/ffmpeg/video_writer.h"

namespace lapar {

cv::Mat readImage(const std::filesystem::path& path, PixelFormat format) {
  SourceOptions options;
  options.image_format = format;
  options.threads = 1;
  auto reader = VideoReader::open(path, options);
  std::optional<Frame> frame = reader->read();
  if (!frame || frame->image.empty())
    throw Error(path.string() + ": no picture could be decoded from the file");
  return frame->image;
}

void writePng(const std::filesystem::path& path, const cv::Mat& bgr) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw Error(path.string() + ": writePng needs an 8-bit BGR image");
  WriterOptions options;
  options.width = bgr.cols;
  options.height = bgr.rows;
  options.codec = VideoCodec::kPng;
  auto writer = VideoWriter::open(path, options);
  Frame frame;
  frame.image = bgr;
  writer->write(frame);
  writer->close();
}

}  // namespace lapar
