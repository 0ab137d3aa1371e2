#include "tests/support/golden_image.h"

#include <filesystem>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/support/test_support.h"

namespace lapar::test {

ImageDiff compareImages(const cv::Mat& a, const cv::Mat& b, int threshold) {
  ImageDiff diff;
  cv::Mat delta;
  cv::absdiff(a, b, delta);
  cv::Mat per_pixel = delta.reshape(1, static_cast<int>(delta.total())).clone();
  cv::reduce(per_pixel, per_pixel, 1, cv::REDUCE_MAX);
  double max_value = 0;
  cv::minMaxLoc(per_pixel, nullptr, &max_value);
  diff.max_delta = static_cast<int>(max_value);
  diff.mean_delta = cv::mean(delta.reshape(1))[0];
  diff.fraction_over =
      static_cast<double>(cv::countNonZero(per_pixel > threshold)) / per_pixel.total();
  return diff;
}

void writeRgbaPng(const std::string& path, const cv::Mat& rgba) {
  cv::Mat bgra;
  cv::cvtColor(rgba, bgra, cv::COLOR_RGBA2BGRA);
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  cv::imwrite(path, bgra);
}

::testing::AssertionResult matchesGolden(const std::string& name, const cv::Mat& rgba,
                                         const ImageTolerance& tolerance) {
  const auto golden_path = sourceDir() / "tests" / "golden" / (name + ".png");
  const auto out_dir = binaryDir() / "test-scratch" / "golden";
  const std::string actual_path = (out_dir / (name + ".actual.png")).string();
  writeRgbaPng(actual_path, rgba);  // always, so a reviewer can look at what was rendered
  cv::Mat golden = cv::imread(golden_path.string(), cv::IMREAD_UNCHANGED);
  if (golden.empty())
    return ::testing::AssertionFailure()
           << "no golden image " << golden_path << "; the actual image is " << actual_path
           << " (review it, then run tests/golden/update.sh " << name << ")";
  if (golden.channels() == 3) cv::cvtColor(golden, golden, cv::COLOR_BGR2RGBA);
  else cv::cvtColor(golden, golden, cv::COLOR_BGRA2RGBA);
  if (golden.size() != rgba.size())
    return ::testing::AssertionFailure() << name << ": golden is " << golden.cols << "x"
                                         << golden.rows << ", actual " << rgba.cols << "x"
                                         << rgba.rows << " (" << actual_path << ")";
  const ImageDiff diff = compareImages(golden, rgba, tolerance.max_channel_delta);
  if (diff.fraction_over <= tolerance.max_fraction_over) return ::testing::AssertionSuccess();
  cv::Mat delta;
  cv::absdiff(golden, rgba, delta);
  delta.convertTo(delta, CV_8U, 8.0);
  writeRgbaPng((out_dir / (name + ".diff.png")).string(), delta);
  return ::testing::AssertionFailure()
         << name << ": " << diff.fraction_over * 100 << "% of pixels differ by more than "
         << tolerance.max_channel_delta << " (allowed " << tolerance.max_fraction_over * 100
         << "%), max delta " << diff.max_delta << ", mean " << diff.mean_delta
         << "; actual " << actual_path << ", diff x8 beside it";
}

}  // namespace lapar::test
