#include "media/ffmpeg/frame_converter.h"

#include <new>
#include <opencv2/core.hpp>

namespace lapar {

namespace {

bool isZeroCopyI420(const AVFrame& frame) {
  const auto format = static_cast<AVPixelFormat>(frame.format);
  return (format == AV_PIX_FMT_YUV420P || format == AV_PIX_FMT_YUVJ420P) && frame.linesize[0] > 0 &&
         frame.linesize[1] > 0 && frame.linesize[2] > 0;
}

int chromaSize(int luma_size) { return (luma_size + 1) / 2; }

}  // namespace

FrameConverter::FrameConverter(const SourceOptions& options, int rotation_cw, YuvMatrix matrix,
                               YuvRange range)
    : options_(options), rotation_cw_(rotation_cw), matrix_(matrix), range_(range) {}

void FrameConverter::convert(const AVFrame& decoded, Frame& out) {
  if (options_.want_image) out.image = toImage(decoded);
  if (options_.want_yuv) out.yuv = toYuv(decoded);
}

cv::Mat FrameConverter::toImage(const AVFrame& decoded) {
  const bool rgba = options_.image_format == PixelFormat::kRgba8;
  cv::Mat image(decoded.height, decoded.width, rgba ? CV_8UC4 : CV_8UC3);
  ff::Scaler::Spec spec;
  spec.src_w = spec.dst_w = decoded.width;
  spec.src_h = spec.dst_h = decoded.height;
  spec.src_format = static_cast<AVPixelFormat>(decoded.format);
  spec.dst_format = rgba ? AV_PIX_FMT_RGBA : AV_PIX_FMT_BGR24;
  spec.matrix = matrix_;
  spec.src_range = range_;
  spec.dst_range = YuvRange::kFull;
  spec.fast = true;  // CPU images feed tracking every frame: speed over the last code values
  uint8_t* dst[4] = {image.data, nullptr, nullptr, nullptr};
  const int dst_stride[4] = {static_cast<int>(image.step), 0, 0, 0};
  image_scaler_.scale(spec, decoded.data, decoded.linesize, dst, dst_stride);
  return rotated(image);
}

YuvPlanes FrameConverter::toYuv(const AVFrame& decoded) {
  YuvPlanes planes;
  planes.matrix = matrix_;
  planes.range = range_;
  const int w = decoded.width;
  const int h = decoded.height;
  if (rotation_cw_ == 0 && isZeroCopyI420(decoded)) {
    // A new reference to the decoder's buffers: they stay alive (and unchanged) while it lives.
    std::shared_ptr<AVFrame> ref(av_frame_clone(&decoded), [](AVFrame* f) { av_frame_free(&f); });
    if (!ref) throw std::bad_alloc();
    planes.y = cv::Mat(h, w, CV_8UC1, ref->data[0], ref->linesize[0]);
    planes.u = cv::Mat(chromaSize(h), chromaSize(w), CV_8UC1, ref->data[1], ref->linesize[1]);
    planes.v = cv::Mat(chromaSize(h), chromaSize(w), CV_8UC1, ref->data[2], ref->linesize[2]);
    planes.owner = std::move(ref);
    return planes;
  }
  cv::Mat y(h, w, CV_8UC1);
  cv::Mat u(chromaSize(h), chromaSize(w), CV_8UC1);
  cv::Mat v(chromaSize(h), chromaSize(w), CV_8UC1);
  const ff::Scaler::Spec spec{w,       h,      static_cast<AVPixelFormat>(decoded.format),
                              w,       h,      AV_PIX_FMT_YUV420P,
                              matrix_, range_, range_};
  uint8_t* dst[4] = {y.data, u.data, v.data, nullptr};
  const int dst_stride[4] = {static_cast<int>(y.step), static_cast<int>(u.step),
                             static_cast<int>(v.step), 0};
  yuv_scaler_.scale(spec, decoded.data, decoded.linesize, dst, dst_stride);
  planes.y = rotated(y);
  planes.u = rotated(u);
  planes.v = rotated(v);
  return planes;
}

cv::Mat FrameConverter::rotated(const cv::Mat& image) const {
  if (rotation_cw_ == 0) return image;
  cv::Mat out;
  const int code = rotation_cw_ == 90    ? cv::ROTATE_90_CLOCKWISE
                   : rotation_cw_ == 180 ? cv::ROTATE_180
                                         : cv::ROTATE_90_COUNTERCLOCKWISE;
  cv::rotate(image, out, code);
  return out;
}

}  // namespace lapar
