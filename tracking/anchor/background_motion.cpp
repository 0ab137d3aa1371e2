#include "tracking/anchor/background_motion.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "media/geometry.h"
#include "tracking/anchor/anchor_geometry.h"
#include "tracking/anchor/anchor_template.h"

namespace lapar {
namespace {

int trackingLevel(const FramePyramid& p, int max_side_px) {
  int level = 0;
  while (level + 1 < p.levelCount() && p.image(level).cols > max_side_px) ++level;
  return level;
}

cv::Matx33d scaled(const cv::Matx33d& h, double f) {  // h in pixels scaled by f
  const cv::Matx33d s(f, 0, 0, 0, f, 0, 0, 0, 1), s_inv(1 / f, 0, 0, 0, 1 / f, 0, 0, 0, 1);
  return s * h * s_inv;
}

}  // namespace

// The kept features that are still off glare, topped up with new corners away from them.
std::vector<cv::Point2f> BackgroundMotion::features(const cv::Mat& image) {
  const cv::Mat glare = glareMask(image, params_.glare_level, 2);
  std::vector<cv::Point2f> points;
  const cv::Rect frame(0, 0, image.cols, image.rows);
  for (const auto& p : kept_)
    if (frame.contains(cv::Point(cvRound(p.x), cvRound(p.y))) && !onMask(glare, p))
      points.push_back(p);
  kept_.clear();
  if (points.size() >= params_.keep_fraction * params_.features && !points.empty()) return points;
  const double min_distance =
      std::max(4.0, std::sqrt(double(image.total()) / (2.0 * params_.features)));
  cv::Mat mask;
  cv::bitwise_not(glare, mask);
  for (const auto& p : points) cv::circle(mask, p, cvRound(min_distance), cv::Scalar(0), -1);
  std::vector<cv::Point2f> fresh;
  const int wanted = params_.features - static_cast<int>(points.size());
  // A low quality floor: a blurred frame still gives corners enough for a motion.
  if (wanted > 0) cv::goodFeaturesToTrack(image, fresh, wanted, 0.003, min_distance, mask, 5);
  points.insert(points.end(), fresh.begin(), fresh.end());
  return points;
}

std::optional<BackgroundStep> BackgroundMotion::estimate(const FramePyramid& previous,
                                                       const FramePyramid& current) {
  if (previous.empty() || previous.size() != current.size()) {
    have_last_ = false;
    kept_.clear();
    return std::nullopt;
  }
  const int level = trackingLevel(current, params_.max_side_px);
  const double f = 1.0 / (1 << level);
  const std::vector<cv::Point2f> from = features(previous.image(level));
  std::optional<BackgroundStep> out;
  std::vector<cv::Point2f> inliers;
  if (static_cast<int>(from.size()) >= params_.min_inliers) {
    const cv::Matx33d guess = have_last_ ? scaled(last_, f) : cv::Matx33d::eye();
    std::vector<cv::Point2f> to, back = from;
    for (const auto& p : from) to.emplace_back(applyHomography(guess, cv::Point2d(p)));
    const std::vector<cv::Mat> prev_levels = previous.levels(level);
    const std::vector<cv::Mat> cur_levels = current.levels(level);
    const int max_level = current.levelCount() - 1 - level;
    const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.03);
    std::vector<uchar> st_fwd, st_bwd;
    std::vector<float> err;
    const cv::Size window(15, 15);
    cv::calcOpticalFlowPyrLK(prev_levels, cur_levels, from, to, st_fwd, err, window, max_level,
                             criteria, cv::OPTFLOW_USE_INITIAL_FLOW);
    cv::calcOpticalFlowPyrLK(cur_levels, prev_levels, to, back, st_bwd, err, window, max_level,
                             criteria, cv::OPTFLOW_USE_INITIAL_FLOW);
    std::vector<cv::Point2f> src, dst;
    for (size_t k = 0; k < from.size(); ++k)
      if (st_fwd[k] && st_bwd[k] && std::isfinite(to[k].x) && std::isfinite(to[k].y) &&
          cv::norm(back[k] - from[k]) <= params_.fb_px) {
        src.push_back(from[k]);
        dst.push_back(to[k]);
      }
    const ModelFit fit = fitModel(MotionModel::kHomography, src, dst, params_.threshold_px);
    const double fraction = src.empty() ? 0.0 : double(fit.inlier_count) / src.size();
    if (fit.ok && fit.inlier_count >= params_.min_inliers &&
        fraction >= params_.min_inlier_fraction) {
      out = BackgroundStep{scaled(fit.h, 1 / f), fit.inlier_count, fraction};
      for (size_t k = 0; k < dst.size(); ++k)
        if (fit.inliers[k]) inliers.push_back(dst[k]);
    }
  }
  have_last_ = out.has_value();
  if (out) last_ = out->h;
  if (params_.keep_fraction > 0) kept_ = std::move(inliers);
  return out;
}

}  // namespace lapar
