#include "render/compositor/color.h"

#include <opencv2/core.hpp>

namespace lapar {

cv::Matx44f rgbToYuvMatrix(YuvMatrix matrix, YuvRange range) {
  const double kr = matrix == YuvMatrix::kBt709 ? 0.2126 : 0.299;
  const double kb = matrix == YuvMatrix::kBt709 ? 0.0722 : 0.114;
  const double kg = 1.0 - kr - kb;
  const bool full = range == YuvRange::kFull;
  const double ys = full ? 1.0 : 219.0 / 255.0, yo = full ? 0.0 : 16.0 / 255.0;
  const double cs = full ? 1.0 : 224.0 / 255.0, co = 128.0 / 255.0;
  // Cb = (B - Y') / (2 (1 - Kb)), Cr = (R - Y') / (2 (1 - Kr)).
  const double cb = 0.5 / (1.0 - kb), cr = 0.5 / (1.0 - kr);
  const cv::Matx44d m(ys * kr, ys * kg, ys * kb, yo,
                      cs * cb * -kr, cs * cb * -kg, cs * cb * (1 - kb), co,
                      cs * cr * (1 - kr), cs * cr * -kg, cs * cr * -kb, co,
                      0, 0, 0, 1);
  return cv::Matx44f(m);
}

cv::Matx44f yuvToRgbMatrix(YuvMatrix matrix, YuvRange range) {
  const cv::Matx44d m(rgbToYuvMatrix(matrix, range));
  return cv::Matx44f(m.inv());
}

}  // namespace lapar
