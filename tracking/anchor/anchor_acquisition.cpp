#include "tracking/anchor/anchor_acquisition.h"

#include <opencv2/features2d.hpp>

#include "tracking/anchor/anchor_geometry.h"

namespace lapar {
namespace {

int detectionLevel(const FramePyramid& frame, int max_side_px) {
  int level = 0;
  while (level + 1 < frame.levelCount() &&
         std::max(frame.image(level).cols, frame.image(level).rows) > max_side_px)
    ++level;
  return level;
}

}  // namespace

FrameKeypoints detectFrameKeypoints(const FramePyramid& frame, int features, int max_side_px) {
  FrameKeypoints out;
  if (frame.empty()) return out;
  const int level = detectionLevel(frame, max_side_px);
  auto orb = cv::ORB::create(features, 1.2f, 8, 31, 0, 2, cv::ORB::HARRIS_SCORE, 31, 10);
  std::vector<cv::KeyPoint> keypoints;
  orb->detectAndCompute(frame.image(level), cv::noArray(), keypoints, out.descriptors);
  const float s = static_cast<float>(1 << level);
  for (const auto& k : keypoints) out.positions.emplace_back(k.pt.x * s, k.pt.y * s);
  return out;
}

std::optional<cv::Matx33d> matchAnchor(const AnchorTemplate& anchor, const FrameKeypoints& frame,
                                       const AcquireParams& params) {
  if (anchor.descriptors().empty() || frame.descriptors.rows < 2) return std::nullopt;
  cv::BFMatcher matcher(cv::NORM_HAMMING);
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(anchor.descriptors(), frame.descriptors, knn, 2);
  std::vector<cv::Point2f> src, dst;
  for (const auto& m : knn) {
    if (m.size() < 2 || m[0].distance >= params.ratio * m[1].distance) continue;
    src.push_back(anchor.keypointPositions()[m[0].queryIdx]);
    dst.push_back(frame.positions[m[0].trainIdx]);
  }
  if (static_cast<int>(src.size()) < params.min_inliers) return std::nullopt;
  // Keypoint positions carry the detection level's error; the model is refined by registration.
  const ModelFit fit = fitModel(anchor.spec().model, src, dst, params.threshold_px);
  if (!fit.ok || fit.inlier_count < params.min_inliers) return std::nullopt;
  if (checkGeometry(fit.h, anchor.quad()) != GeometryFault::kNone) return std::nullopt;
  return fit.h;
}

}  // namespace lapar
