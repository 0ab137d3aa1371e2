#include "tracking/anchor/anchor_geometry.h"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "media/geometry.h"

namespace lapar {
namespace {

bool finite(const cv::Matx33d& h) {
  for (double v : h.val)
    if (!std::isfinite(v)) return false;
  return true;
}

double quadArea(const std::vector<cv::Point2d>& q) { return std::abs(signedArea(q)); }

// The (x, y) Jacobian of h at p.
cv::Matx22d jacobian(const cv::Matx33d& h, const cv::Point2d& p) {
  const double w = h(2, 0) * p.x + h(2, 1) * p.y + h(2, 2);
  const cv::Point2d q = applyHomography(h, p);
  return {(h(0, 0) - q.x * h(2, 0)) / w, (h(0, 1) - q.x * h(2, 1)) / w,
          (h(1, 0) - q.y * h(2, 0)) / w, (h(1, 1) - q.y * h(2, 1)) / w};
}

ModelFit translationFit(const std::vector<cv::Point2f>& src, const std::vector<cv::Point2f>& dst,
                        double threshold_px) {
  // Every displacement is a hypothesis (n is small): keep the one most others agree with.
  const size_t n = src.size();
  size_t best = 0, best_count = 0;
  for (size_t i = 0; i < n; ++i) {
    const cv::Point2f d = dst[i] - src[i];
    size_t count = 0;
    for (size_t j = 0; j < n; ++j) count += cv::norm(dst[j] - src[j] - d) <= threshold_px;
    if (count > best_count) best = i, best_count = count;
  }
  ModelFit fit;
  if (n == 0) return fit;
  const cv::Point2f d = dst[best] - src[best];
  cv::Point2d mean;
  int count = 0;
  for (size_t j = 0; j < n; ++j)
    if (cv::norm(dst[j] - src[j] - d) <= threshold_px) mean += cv::Point2d(dst[j] - src[j]), ++count;
  mean *= 1.0 / std::max(count, 1);
  fit.h = translation(mean.x, mean.y);
  fit.ok = true;
  return fit;
}

}  // namespace

std::vector<double> residuals(const cv::Matx33d& h, const std::vector<cv::Point2f>& src,
                              const std::vector<cv::Point2f>& dst) {
  std::vector<double> r(src.size());
  for (size_t i = 0; i < src.size(); ++i)
    r[i] = cv::norm(applyHomography(h, cv::Point2d(src[i])) - cv::Point2d(dst[i]));
  return r;
}

ModelFit fitModel(MotionModel model, const std::vector<cv::Point2f>& src,
                  const std::vector<cv::Point2f>& dst, double threshold_px) {
  ModelFit fit;
  CV_Assert(src.size() == dst.size());
  if (static_cast<int>(src.size()) < 2 * minimalSampleSize(model)) return fit;
  switch (model) {
    case MotionModel::kHomography: {
      const cv::Mat h = cv::findHomography(src, dst, cv::USAC_MAGSAC, threshold_px, cv::noArray(),
                                           1000, 0.999);
      if (h.empty()) return fit;
      fit.h = cv::Matx33d(h);
      fit.ok = true;
      break;
    }
    case MotionModel::kSimilarity: {
      const cv::Mat a = cv::estimateAffinePartial2D(src, dst, cv::noArray(), cv::RANSAC,
                                                    threshold_px, 2000, 0.999, 10);
      if (a.empty()) return fit;
      fit.h = fromAffine(a);
      fit.ok = true;
      break;
    }
    case MotionModel::kTranslation: fit = translationFit(src, dst, threshold_px); break;
  }
  if (!fit.ok || !finite(fit.h)) return ModelFit{};

  // Inliers by our own threshold, then a least-squares refit on them for sub-pixel accuracy.
  auto classify = [&](const cv::Matx33d& h) {
    const std::vector<double> r = residuals(h, src, dst);
    fit.inliers.assign(src.size(), 0);
    fit.inlier_count = 0;
    double sum = 0;
    for (size_t i = 0; i < r.size(); ++i)
      if (r[i] <= threshold_px) fit.inliers[i] = 1, ++fit.inlier_count, sum += r[i] * r[i];
    fit.rms_px = fit.inlier_count ? std::sqrt(sum / fit.inlier_count) : 0.0;
  };
  classify(fit.h);
  if (fit.inlier_count < 2 * minimalSampleSize(model)) return ModelFit{};
  std::vector<cv::Point2f> s, d;
  for (size_t i = 0; i < src.size(); ++i)
    if (fit.inliers[i]) s.push_back(src[i]), d.push_back(dst[i]);
  cv::Matx33d refined = fit.h;
  if (model == MotionModel::kHomography) {
    const cv::Mat h = cv::findHomography(s, d, 0);
    if (!h.empty()) refined = cv::Matx33d(h);
  } else if (model == MotionModel::kSimilarity) {
    const cv::Mat a = cv::estimateAffinePartial2D(s, d, cv::noArray(), cv::LMEDS);
    if (!a.empty()) refined = fromAffine(a);
  }
  if (finite(refined)) {
    fit.h = normalizeHomography(refined);
    classify(fit.h);
  }
  fit.ok = fit.inlier_count >= 2 * minimalSampleSize(model);
  return fit;
}

std::string toString(GeometryFault fault) {
  switch (fault) {
    case GeometryFault::kNone: return "ok";
    case GeometryFault::kNotFinite: return "not finite";
    case GeometryFault::kPerspective: return "implausible perspective";
    case GeometryFault::kFlipped: return "mirrored";
    case GeometryFault::kNotConvex: return "not convex";
    case GeometryFault::kAreaRatio: return "implausible area";
    case GeometryFault::kConditioning: return "ill-conditioned";
  }
  return "unknown";
}

GeometryFault checkGeometry(const cv::Matx33d& h, const std::vector<cv::Point2d>& quad,
                            const GeometryLimits& limits) {
  CV_Assert(quad.size() == 4);
  if (!finite(h)) return GeometryFault::kNotFinite;
  double w_min = 1e300, w_max = -1e300;
  for (const auto& p : quad) {
    const double w = h(2, 0) * p.x + h(2, 1) * p.y + h(2, 2);
    w_min = std::min(w_min, w);
    w_max = std::max(w_max, w);
  }
  // All corners in front (same sign of w; scale h so that it is positive).
  if (w_min * w_max <= 0) return GeometryFault::kPerspective;
  if (std::max(std::abs(w_min), std::abs(w_max)) >
      limits.max_depth_ratio * std::min(std::abs(w_min), std::abs(w_max)))
    return GeometryFault::kPerspective;

  const std::vector<cv::Point2d> mapped = mapPoints(h, quad);
  const double ref_area = signedArea(quad), new_area = signedArea(mapped);
  if (ref_area == 0) return GeometryFault::kNotFinite;
  if (new_area / ref_area <= 0) return GeometryFault::kFlipped;
  // Convex and in the same order: every turn has the sign of the reference's winding.
  for (int i = 0; i < 4; ++i) {
    const cv::Point2d a = mapped[i], b = mapped[(i + 1) % 4], c = mapped[(i + 2) % 4];
    const double turn = (b - a).cross(c - b);
    if (turn * ref_area <= 0) return GeometryFault::kNotConvex;
  }
  const double ratio = std::abs(new_area / ref_area);
  if (ratio < limits.min_area_ratio || ratio > limits.max_area_ratio)
    return GeometryFault::kAreaRatio;

  cv::Point2d centre;
  for (const auto& p : quad) centre += p * 0.25;
  cv::Matx<double, 2, 1> sv;
  cv::SVD::compute(jacobian(h, centre), sv, cv::SVD::NO_UV);
  if (!(sv(1) > 0) || sv(0) / sv(1) > limits.max_anisotropy) return GeometryFault::kConditioning;
  return GeometryFault::kNone;
}

double areaChange(const cv::Matx33d& before, const cv::Matx33d& after,
                  const std::vector<cv::Point2d>& quad) {
  const double a = quadArea(mapPoints(before, quad)), b = quadArea(mapPoints(after, quad));
  if (a <= 0 || b <= 0) return 1e9;
  return std::max(a, b) / std::min(a, b);
}

double cornerShift(const cv::Matx33d& a, const cv::Matx33d& b,
                   const std::vector<cv::Point2d>& quad) {
  double worst = 0;
  for (const auto& p : quad)
    worst = std::max(worst, cv::norm(applyHomography(a, p) - applyHomography(b, p)));
  return worst;
}

std::vector<cv::Point2d> boxCorners(const cv::Rect2d& box) {
  return {{box.x, box.y},
          {box.x + box.width, box.y},
          {box.x + box.width, box.y + box.height},
          {box.x, box.y + box.height}};
}

std::vector<cv::Point2d> mapPoints(const cv::Matx33d& h, const std::vector<cv::Point2d>& points) {
  std::vector<cv::Point2d> out;
  out.reserve(points.size());
  for (const auto& p : points) out.push_back(applyHomography(h, p));
  return out;
}

cv::Matx33d fromAffine(const cv::Mat& affine_2x3) {
  cv::Mat a;
  affine_2x3.convertTo(a, CV_64F);
  return {a.at<double>(0, 0), a.at<double>(0, 1), a.at<double>(0, 2),
          a.at<double>(1, 0), a.at<double>(1, 1), a.at<double>(1, 2),
          0, 0, 1};
}

cv::Matx33d translation(double dx, double dy) { return {1, 0, dx, 0, 1, dy, 0, 0, 1}; }

cv::Matx33d scaleAbout(const cv::Point2d& centre, double s, double dx, double dy) {
  return {s, 0, centre.x * (1 - s) + dx, 0, s, centre.y * (1 - s) + dy, 0, 0, 1};
}

bool onMask(const cv::Mat& mask, const cv::Point2d& p) {
  const cv::Point ip(cvRound(p.x), cvRound(p.y));
  return !mask.empty() && cv::Rect(0, 0, mask.cols, mask.rows).contains(ip) &&
         mask.at<uchar>(ip) != 0;
}

}  // namespace lapar
