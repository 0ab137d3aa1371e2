#include "lesson/player/lesson_placement.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace lapar {

FrameMapping FrameMapping::screen(cv::Size reference, cv::Size frame) {
  if (reference.width <= 0 || reference.height <= 0) return {};
  const double sx = static_cast<double>(frame.width) / reference.width;
  const double sy = static_cast<double>(frame.height) / reference.height;
  // x' = (x + 0.5) * sx - 0.5: pixel edges onto pixel edges, as screenToFrame.
  return {cv::Matx33d(sx, 0, 0.5 * sx - 0.5, 0, sy, 0.5 * sy - 0.5, 0, 0, 1)};
}

std::optional<cv::Point2f> FrameMapping::map(const cv::Point2d& p) const {
  const cv::Vec3d q = reference_to_frame * cv::Vec3d(p.x, p.y, 1.0);
  if (!(q[2] > 1e-9)) return std::nullopt;
  return cv::Point2f(static_cast<float>(q[0] / q[2]), static_cast<float>(q[1] / q[2]));
}

std::vector<cv::Point2f> FrameMapping::map(const std::vector<cv::Point2d>& points) const {
  std::vector<cv::Point2f> out;
  out.reserve(points.size());
  for (const cv::Point2d& p : points) {
    const auto q = map(p);
    if (!q) return {};
    out.push_back(*q);
  }
  return out;
}

double FrameMapping::scaleAt(const cv::Point2d& p) const {
  const auto o = map(p), x = map(p + cv::Point2d(1, 0)), y = map(p + cv::Point2d(0, 1));
  if (!o || !x || !y) return 1.0;
  const double area = std::abs((*x - *o).cross(*y - *o));
  return std::sqrt(area);
}

const AnchorState* findAnchorState(const SceneState& scene, const std::string& id) {
  for (const AnchorState& a : scene.anchors)
    if (a.id == id) return &a;
  return nullptr;
}

std::optional<FrameMapping> currentMapping(const std::string& anchor, const SceneState& scene,
                                           cv::Size reference, cv::Size frame) {
  if (anchor.empty()) return FrameMapping::screen(reference, frame);
  const AnchorState* state = findAnchorState(scene, anchor);
  if (!state || !hasPose(state->status)) return std::nullopt;
  return FrameMapping{state->reference_to_frame};
}

std::optional<std::vector<cv::Point2f>> targetInFrame(const LessonTarget& target,
                                                      const SceneState& scene,
                                                      cv::Size reference, cv::Size frame) {
  const auto mapping = currentMapping(target.anchor, scene, reference, frame);
  if (!mapping) return std::nullopt;
  std::vector<cv::Point2f> outline = mapping->map(target.region.outline);
  if (outline.empty()) return std::nullopt;
  return outline;
}

bool insidePolygon(const std::vector<cv::Point2f>& polygon, const cv::Point2d& p) {
  if (polygon.size() < 3) return false;
  return cv::pointPolygonTest(polygon, cv::Point2f(static_cast<float>(p.x),
                                                   static_cast<float>(p.y)), false) >= 0;
}

}  // namespace lapar
