#pragma once
// Colour conversion between 8-bit Y'CbCr (BT.601 / BT.709, limited or full range) and R'G'B',
// as affine 4x4 matrices on normalised texture values (0..1), for the shaders' uniforms.
// Blending happens on the gamma-encoded values, as video pipelines (and ffmpeg's overlay) do.

#include <opencv2/core/matx.hpp>

#include "media/frame.h"

namespace lapar {

// rgb (0..1) -> (y, u, v, 1) in 0..1 texture units. Row-major.
cv::Matx44f rgbToYuvMatrix(YuvMatrix matrix, YuvRange range);
// (y, u, v, 1) -> (r, g, b, 1). Row-major; the inverse of rgbToYuvMatrix.
cv::Matx44f yuvToRgbMatrix(YuvMatrix matrix, YuvRange range);

}  // namespace lapar
