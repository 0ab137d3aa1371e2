#include "media/ffmpeg/yuv_resampler.h"

#include "media/error.h"
#include "media/ffmpeg/ffmpeg_util.h"

namespace lapar {

// Scaling and converting in one swscale pass misses its SIMD paths; scaling the planes and
// then converting at the small size takes both fast paths (1080p -> 720p BGR in ~1 ms).
struct YuvResampler::Impl {
  ff::Scaler plane_scaler, bgr_scaler;
  YuvPlanes small;  // the last frame's planes, scaled

  void scalePlanes(const YuvPlanes& yuv, cv::Size size) {
    if (yuv.empty()) throw Error("YuvResampler: the frame has no YUV planes");
    if (size.width < 2 || size.height < 2) throw Error("YuvResampler: output size too small");
    if (size == yuv.y.size()) {
      small = yuv;  // nothing to scale: share them
      return;
    }
    // New buffers every frame: what was handed out (e.g. a tracker's previous frame) stays.
    cv::Mat y(size, CV_8UC1);
    cv::Mat u((size.height + 1) / 2, (size.width + 1) / 2, CV_8UC1);
    cv::Mat v(u.size(), CV_8UC1);
    ff::Scaler::Spec spec;
    spec.src_w = yuv.y.cols;
    spec.src_h = yuv.y.rows;
    spec.src_format = AV_PIX_FMT_YUV420P;
    spec.dst_w = size.width;
    spec.dst_h = size.height;
    spec.dst_format = AV_PIX_FMT_YUV420P;
    spec.matrix = yuv.matrix;
    spec.src_range = spec.dst_range = yuv.range;
    spec.fast = true;  // tracking input: speed over the last code values
    const uint8_t* src[4] = {yuv.y.data, yuv.u.data, yuv.v.data, nullptr};
    const int src_stride[4] = {static_cast<int>(yuv.y.step), static_cast<int>(yuv.u.step),
                               static_cast<int>(yuv.v.step), 0};
    uint8_t* dst[4] = {y.data, u.data, v.data, nullptr};
    const int dst_stride[4] = {static_cast<int>(y.step), static_cast<int>(u.step),
                               static_cast<int>(v.step), 0};
    plane_scaler.scale(spec, src, src_stride, dst, dst_stride);
    small = YuvPlanes{y, u, v, yuv.matrix, yuv.range, nullptr};
  }

  cv::Mat toBgr() {
    const cv::Mat &y = small.y, &u = small.u, &v = small.v;
    cv::Mat out(y.size(), CV_8UC3);
    ff::Scaler::Spec spec;
    spec.src_w = spec.dst_w = y.cols;
    spec.src_h = spec.dst_h = y.rows;
    spec.src_format = AV_PIX_FMT_YUV420P;
    spec.dst_format = AV_PIX_FMT_BGR24;
    spec.matrix = small.matrix;
    spec.src_range = small.range;
    spec.dst_range = YuvRange::kFull;
    spec.fast = true;
    const uint8_t* src[4] = {y.data, u.data, v.data, nullptr};
    const int src_stride[4] = {static_cast<int>(y.step), static_cast<int>(u.step),
                               static_cast<int>(v.step), 0};
    uint8_t* dst[4] = {out.data, nullptr, nullptr, nullptr};
    const int dst_stride[4] = {static_cast<int>(out.step), 0, 0, 0};
    bgr_scaler.scale(spec, src, src_stride, dst, dst_stride);
    return out;
  }
};

YuvResampler::YuvResampler() : impl_(std::make_unique<Impl>()) {}
YuvResampler::~YuvResampler() = default;
YuvResampler::YuvResampler(YuvResampler&&) noexcept = default;
YuvResampler& YuvResampler::operator=(YuvResampler&&) noexcept = default;

void YuvResampler::resample(const YuvPlanes& yuv, cv::Size size) { impl_->scalePlanes(yuv, size); }

const YuvPlanes& YuvResampler::planes() const { return impl_->small; }

cv::Mat YuvResampler::bgr() {
  if (impl_->small.empty()) throw Error("YuvResampler: bgr() before resample()");
  return impl_->toBgr();
}

}  // namespace lapar
