#pragma once
// Golden-image comparison (Filament's EXPECT_IMAGE, Magnum's CompareImageToFile): an image is
// compared with tests/golden/<name>.png under an explicit tolerance: the largest per-channel
// difference allowed, and the share of pixels allowed to exceed it. On failure (or when the
// golden is missing) the actual image and an amplified diff are written under
// <build>/test-scratch/golden/, and tests/golden/update.sh promotes actual images after review.
// One set of goldens, made on Mesa llvmpipe.

#include <string>

#include <gtest/gtest.h>
#include <opencv2/core/mat.hpp>

namespace lapar::test {

struct ImageTolerance {
  int max_channel_delta = 2;         // per channel, 8-bit levels
  double max_fraction_over = 0.001;  // of pixels whose largest delta exceeds max_channel_delta
};

struct ImageDiff {
  int max_delta = 0;
  double mean_delta = 0;
  double fraction_over = 0;
};

// Compares two images of the same size and type (any 8-bit channel count).
ImageDiff compareImages(const cv::Mat& a, const cv::Mat& b, int threshold);

// `rgba`: CV_8UC4 RGBA (as the compositor reads back). Golden files are stored as RGB(A) PNG.
::testing::AssertionResult matchesGolden(const std::string& name, const cv::Mat& rgba,
                                         const ImageTolerance& tolerance = {});

// Writes an RGBA image as PNG (for looking at it).
void writeRgbaPng(const std::string& path, const cv::Mat& rgba);

}  // namespace lapar::test
