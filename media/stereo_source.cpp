#include "media/stereo_source.h"

#include "media/error.h"
#include "media/message_text.h"

namespace lapar {
namespace {

YuvPlanes halfPlanes(const YuvPlanes& planes, bool right) {
  YuvPlanes out = planes;
  const int w = planes.y.cols / 2, cw = planes.u.cols / 2;
  out.y = planes.y.colRange(right ? w : 0, right ? 2 * w : w);
  out.u = planes.u.colRange(right ? cw : 0, right ? 2 * cw : cw);
  out.v = planes.v.colRange(right ? cw : 0, right ? 2 * cw : cw);
  return out;
}

}  // namespace

StereoFrame splitSideBySide(const Frame& frame) {
  const int w = frame.width();
  if (w % 2 != 0)
    throw Error("side-by-side stereo frame " + std::to_string(frame.index) + " is " +
                sizeText(w, frame.height()) + ": an odd width cannot split into two views");
  if (!frame.yuv.empty() && w % 4 != 0)
    throw Error("side-by-side stereo frame " + std::to_string(frame.index) + " is " +
                sizeText(w, frame.height()) +
                ": with 4:2:0 planes each view's width must be even (width a multiple of 4)");
  StereoFrame out{frame, frame};
  if (!frame.image.empty()) {
    out.left.image = frame.image.colRange(0, w / 2);
    out.right.image = frame.image.colRange(w / 2, w);
  }
  if (!frame.yuv.empty()) {
    out.left.yuv = halfPlanes(frame.yuv, false);
    out.right.yuv = halfPlanes(frame.yuv, true);
  }
  return out;
}

std::unique_ptr<StereoSource> StereoSource::openSideBySide(const std::string& spec,
                                                           const SourceOptions& options) {
  return std::make_unique<StereoSource>(openFrameSource(spec, options), nullptr);
}

std::unique_ptr<StereoSource> StereoSource::openPair(const std::string& left_spec,
                                                     const std::string& right_spec,
                                                     const SourceOptions& options) {
  return std::make_unique<StereoSource>(openFrameSource(left_spec, options),
                                        openFrameSource(right_spec, options));
}

StereoSource::StereoSource(std::unique_ptr<FrameSource> left, std::unique_ptr<FrameSource> right)
    : left_(std::move(left)), right_(std::move(right)) {
  const StreamInfo& l = left_->info();
  if (!right_) {
    if (l.width % 2 != 0)
      throw Error(l.path + ": " + sizeText(l.width, l.height) +
                  " has an odd width; a side-by-side stereo video holds two views of equal width");
    width_ = l.width / 2;
    height_ = l.height;
    return;
  }
  const StreamInfo& r = right_->info();
  if (l.width != r.width || l.height != r.height)
    throw Error("stereo streams differ in size: " + l.path + " is " + sizeText(l.width, l.height) +
                ", " + r.path + " is " + sizeText(r.width, r.height));
  width_ = l.width;
  height_ = l.height;
}

std::optional<StereoFrame> StereoSource::read() {
  auto left = left_->read();
  if (!left) return std::nullopt;
  if (!right_) return splitSideBySide(*left);
  auto right = right_->read();
  if (!right) return std::nullopt;
  right->pts_us = left->pts_us;  // one timeline: the left stream's
  right->index = left->index;
  return StereoFrame{std::move(*left), std::move(*right)};
}

}  // namespace lapar
