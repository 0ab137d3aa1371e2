#pragma once
// Synthetic sequences for the anchor tests: a seeded procedural texture seen by a virtual
// camera (a homography per frame), with optional occluders, so that every frame's true
// reference -> frame homography is known exactly. Small frames keep the tests fast.

#include <functional>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>

#include "media/frame.h"

namespace lapar::test {

// Blobs, bars and speckle at several scales (grey), seeded.
cv::Mat proceduralTexture(cv::Size size, uint64_t seed);

// texture -> frame for a camera looking at texture point `centre` with zoom, roll (radians)
// and a little perspective.
cv::Matx33d viewOf(cv::Size frame, cv::Point2d centre, double zoom = 1.0, double roll = 0.0,
                   cv::Vec2d tilt = {0, 0});

struct SceneFrame {
  Frame frame;              // grey image (CV_8UC1) in Frame::image
  cv::Matx33d truth;        // reference (frame 0) -> this frame
};

// Renders frames k = 0..count-1 of `texture` under view(k); the reference is frame 0.
// `paint(k, image)` may draw occluders afterwards. Noise is seeded per frame.
std::vector<SceneFrame> renderSequence(const cv::Mat& texture, cv::Size frame_size, int count,
                                       const std::function<cv::Matx33d(int)>& view,
                                       const std::function<void(int, cv::Mat&)>& paint = {},
                                       double noise_sigma = 1.5);

// Error in pixels of `h` against the truth at point p.
double pointError(const cv::Matx33d& h, const cv::Matx33d& truth, const cv::Point2d& p);

}  // namespace lapar::test
