#pragma once
// Blends a premultiplied RGBA8 overlay patch over I420 planes in Y'CbCr, on the CPU: the export
// fast path's last step. The overlay is drawn with GL; only its dirty rectangles are read back,
// and the video planes never go through GL at all (no upload, no plane readback).
//
// Same arithmetic as shaders/overlay_to_yuv.frag.glsl with (ONE, ONE_MINUS_SRC_ALPHA) blending:
// conversion is affine, so converting the premultiplied colour (the offset scaled by alpha)
// and blending equals converting the blend; a chroma sample takes the mean of its 2x2 block.

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>

#include "media/frame.h"

namespace lapar {

// `rgba`: CV_8UC4, premultiplied, placed with its top-left pixel at `at` of the luma plane;
// `at` and the patch size must be even and the patch inside the planes. `rgb_to_yuv`: as
// rgbToYuvMatrix (normalised units). Writes into `planes` in place.
void blendOverlayIntoI420(const cv::Mat& rgba, cv::Point at, const cv::Matx44f& rgb_to_yuv,
                          YuvPlanes& planes);

}  // namespace lapar
