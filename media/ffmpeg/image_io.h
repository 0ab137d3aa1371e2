#pragma once
// Still images through FFmpeg (PNG, JPEG, BMP, TIFF, WebP, ... whatever it decodes), so the
// lapar binary does not load OpenCV's imgcodecs and the ~300 libraries it drags in (GDAL, GDCM,
// HDF5: ~45 MB of memory and a slower start). Errors name the file and the reason.

#include <filesystem>

#include <opencv2/core/mat.hpp>

#include "media/frame_source.h"

namespace lapar {

// The first frame of an image file: CV_8UC3 BGR or CV_8UC4 RGBA (alpha kept when the file has
// it, else opaque). Throws lapar::Error.
cv::Mat readImage(const std::filesystem::path& path, PixelFormat format = PixelFormat::kBgr8);

// Writes a PNG from CV_8UC3 BGR. Throws lapar::Error.
void writePng(const std::filesystem::path& path, const cv::Mat& bgr);

}  // namespace lapar
