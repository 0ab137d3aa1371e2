#include "tests/tracking/anchor_test_scenes.h"

#include <opencv2/imgproc.hpp>

#include "media/geometry.h"

namespace lapar::test {

cv::Mat proceduralTexture(cv::Size size, uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat t(size, CV_8UC1, cv::Scalar(128));
  const int area = size.area();
  for (int i = 0; i < area / 900; ++i) {
    const cv::Point c(rng.uniform(0, size.width), rng.uniform(0, size.height));
    const int r = rng.uniform(3, 22);
    const int v = rng.uniform(20, 236);
    if (rng.uniform(0, 3) == 0)
      cv::rectangle(t, c, c + cv::Point(rng.uniform(-30, 30), rng.uniform(-30, 30)), v,
                    cv::FILLED);
    else
      cv::circle(t, c, r, v, cv::FILLED, cv::LINE_AA);
  }
  cv::Mat speckle(size, CV_8UC1);
  rng.fill(speckle, cv::RNG::UNIFORM, 0, 40);
  cv::GaussianBlur(speckle, speckle, cv::Size(), 1.2);
  cv::add(t, speckle, t);
  cv::GaussianBlur(t, t, cv::Size(), 0.8);
  return t;
}

cv::Matx33d viewOf(cv::Size frame, cv::Point2d centre, double zoom, double roll, cv::Vec2d tilt) {
  const double cx = (frame.width - 1) / 2.0, cy = (frame.height - 1) / 2.0;
  const double c = std::cos(roll) * zoom, s = std::sin(roll) * zoom;
  const cv::Matx33d to_centre(1, 0, -centre.x, 0, 1, -centre.y, 0, 0, 1);
  const cv::Matx33d rotate(c, -s, 0, s, c, 0, 0, 0, 1);
  const cv::Matx33d persp(1, 0, 0, 0, 1, 0, tilt[0] / frame.width, tilt[1] / frame.height, 1);
  const cv::Matx33d to_frame(1, 0, cx, 0, 1, cy, 0, 0, 1);
  return to_frame * persp * rotate * to_centre;
}

std::vector<SceneFrame> renderSequence(const cv::Mat& texture, cv::Size frame_size, int count,
                                       const std::function<cv::Matx33d(int)>& view,
                                       const std::function<void(int, cv::Mat&)>& paint,
                                       double noise_sigma) {
  std::vector<SceneFrame> out;
  const cv::Matx33d first_inv = view(0).inv();
  cv::RNG rng(99);
  for (int k = 0; k < count; ++k) {
    SceneFrame f;
    cv::warpPerspective(texture, f.frame.image, view(k), frame_size, cv::INTER_LINEAR,
                        cv::BORDER_CONSTANT, cv::Scalar(20));
    if (paint) paint(k, f.frame.image);
    if (noise_sigma > 0) {
      cv::Mat noise(frame_size, CV_16SC1);
      rng.fill(noise, cv::RNG::NORMAL, 0, noise_sigma);
      cv::add(f.frame.image, noise, f.frame.image, cv::noArray(), CV_8U);
    }
    f.frame.index = k;
    f.frame.pts_us = k * 33333;
    f.truth = view(k) * first_inv;
    out.push_back(std::move(f));
  }
  return out;
}

double pointError(const cv::Matx33d& h, const cv::Matx33d& truth, const cv::Point2d& p) {
  return cv::norm(applyHomography(h, p) - applyHomography(truth, p));
}

}  // namespace lapar::test
