#include "tracking/anchor_template.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "media/error.h"
#include "tracking/anchor_geometry.h"
#include "tracking/geometry.h"

namespace lapar {
namespace {

constexpr int kGainGridStepPx = 3;
constexpr int kCells = 4;
constexpr double kMinCellVariance = 16.0;  // cells flatter than this say nothing
constexpr double kClearCellNcc = 0.85;
constexpr int kMinForHomography = 24;  // measured corners for a homography correction

// Sums for the normalised cross-correlation of paired samples a (template), b (frame).
struct Moments {
  double sa = 0, saa = 0, sb = 0, sbb = 0, sab = 0;
  int n = 0;
  void add(double a, double b) { sa += a, saa += a * a, sb += b, sbb += b * b, sab += a * b, ++n; }
  double meanA() const { return sa / n; }
  double meanB() const { return sb / n; }
  double varA() const { return saa / n - meanA() * meanA(); }
  double varB() const { return sbb / n - meanB() * meanB(); }
  double ncc() const {
    const double v = varA() * varB();
    return v > 1e-9 ? (sab / n - meanA() * meanB()) / std::sqrt(v) : 0.0;
  }
};
constexpr double kMaxLevelScale = 1.5;  // sample the frame level whose scale is closest to 1

int minCorners(MotionModel model) { return std::max(8, 2 * minimalSampleSize(model) + 2); }

std::vector<cv::Point> toIntPolygon(const cv::Matx33d& h, const std::vector<cv::Point2d>& pts) {
  std::vector<cv::Point> out;
  for (const auto& p : pts) {
    const cv::Point2d q = applyHomography(h, p);
    out.emplace_back(cvRound(q.x), cvRound(q.y));
  }
  return out;
}

double localScale(const cv::Matx33d& h, const cv::Point2d& p) {
  // Area scale of h near p, from a small square's image.
  const double d = 4.0;
  const std::vector<cv::Point2d> sq = {p, p + cv::Point2d(d, 0), p + cv::Point2d(d, d),
                                       p + cv::Point2d(0, d)};
  return std::sqrt(std::abs(signedArea(mapPoints(h, sq))) / (d * d));
}

bool inside(const cv::Point2d& p, cv::Size size, double margin) {
  return p.x >= margin && p.y >= margin && p.x <= size.width - 1 - margin &&
         p.y <= size.height - 1 - margin;
}

}  // namespace

AnchorTemplate::AnchorTemplate(const AnchorSpec& spec, const cv::Mat& reference,
                               const TemplateParams& params)
    : spec_(spec), params_(params), reference_size_(reference.size()) {
  CV_Assert(reference.type() == CV_8UC1);
  support_ = grownToAtLeast(spec.region, params.min_support_px);
  const cv::Rect2d box = boundingBox(support_);
  quad_ = boxCorners(box);
  template_scale_ = std::min(1.0, params.max_template_px / std::max(box.width, box.height));
  const double t = template_scale_;
  const int margin = params.window.width + 4;
  const double ox = std::floor(box.x - margin / t), oy = std::floor(box.y - margin / t);
  template_to_reference_ = {1 / t, 0, ox, 0, 1 / t, oy, 0, 0, 1};
  const cv::Size size(static_cast<int>(std::ceil(box.width * t)) + 2 * margin + 1,
                      static_cast<int>(std::ceil(box.height * t)) + 2 * margin + 1);
  cv::Mat source = reference;
  if (t < 1) cv::GaussianBlur(reference, source, cv::Size(), 0.5 / t);  // no aliasing
  cv::warpAffine(source, patch_, cv::Mat(cv::Matx23d(1 / t, 0, ox, 0, 1 / t, oy)), size,
                 cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REFLECT_101);
  support_mask_ = cv::Mat::zeros(size, CV_8U);
  cv::fillPoly(support_mask_,
               std::vector<std::vector<cv::Point>>{toIntPolygon(template_to_reference_.inv(),
                                                                support_)},
               255);
  for (const double sigma : params.blur_levels_px) {
    Blurred b;
    cv::Mat blurred;  // a new buffer: blurring into a header of patch_ would blur patch_
    if (sigma > 0)
      cv::GaussianBlur(patch_, blurred, cv::Size(), sigma);
    else
      blurred = patch_;
    b.sharpness = sharpness(blurred);
    cv::buildOpticalFlowPyramid(blurred, b.pyramid, params.window, params.max_level, true,
                                cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, false);
    blurred_.push_back(std::move(b));
  }
  detectCorners(reference);
  computeDescriptors(reference);
}

void AnchorTemplate::detectCorners(const cv::Mat&) {
  cv::Mat mask;
  cv::erode(support_mask_, mask, cv::Mat(), cv::Point(-1, -1), 2);
  const double area = cv::countNonZero(mask);
  const double min_distance = std::clamp(std::sqrt(area / (params_.max_corners * 2.0)), 3.0, 12.0);
  // Candidates down to a weak response, then taken round-robin from a 4 x 4 grid (strongest
  // first in each cell): features spread over the region, so that an instrument over the
  // most textured part does not take all of them away.
  std::vector<cv::Point2f> candidates;
  cv::goodFeaturesToTrack(patch_, candidates, params_.max_corners * 4, 0.002, min_distance, mask,
                          3);
  std::array<std::vector<cv::Point2f>, kCells * kCells> cells;
  for (const auto& c : candidates)
    cells[std::min(kCells - 1, static_cast<int>(c.y * kCells / patch_.rows)) * kCells +
          std::min(kCells - 1, static_cast<int>(c.x * kCells / patch_.cols))]
        .push_back(c);
  for (size_t rank = 0; static_cast<int>(template_corners_.size()) < params_.max_corners; ++rank) {
    bool any = false;
    for (const auto& cell : cells) {
      if (rank >= cell.size()) continue;
      any = true;
      if (static_cast<int>(template_corners_.size()) < params_.max_corners)
        template_corners_.push_back(cell[rank]);
    }
    if (!any) break;
  }
  const int needed = minCorners(spec_.model);
  if (static_cast<int>(template_corners_.size()) < needed)
    throw Error("anchor '" + spec_.id + "': too little texture inside the region (" +
                std::to_string(template_corners_.size()) + " corner features, at least " +
                std::to_string(needed) + " needed); pick a textured spot or a larger region");
  for (const auto& c : template_corners_)
    corners_.emplace_back(applyHomography(template_to_reference_, cv::Point2d(c)));
}

void AnchorTemplate::computeDescriptors(const cv::Mat& reference) {
  AnchorRegion grown_region = spec_.region;
  grown_region.outline = support_;
  const std::vector<cv::Point2d> grown = grownToAtLeast(grown_region, params_.acquire_min_px);
  constexpr int kEdge = 32;
  const cv::Rect image(0, 0, reference.cols, reference.rows);
  const cv::Rect2d gb = boundingBox(grown);
  const cv::Rect crop = cv::Rect(cvFloor(gb.x) - kEdge, cvFloor(gb.y) - kEdge,
                                 cvCeil(gb.width) + 2 * kEdge, cvCeil(gb.height) + 2 * kEdge) &
                        image;
  if (crop.empty()) return;
  cv::Mat mask = cv::Mat::zeros(crop.size(), CV_8U);
  cv::fillPoly(mask,
               std::vector<std::vector<cv::Point>>{
                   toIntPolygon(translation(-crop.x, -crop.y), grown)},
               255);
  auto orb = cv::ORB::create(params_.acquire_features, 1.2f, 8, 31, 0, 2, cv::ORB::HARRIS_SCORE,
                             31, 10);
  std::vector<cv::KeyPoint> keypoints;
  orb->detectAndCompute(reference(crop), mask, keypoints, descriptors_);
  for (const auto& k : keypoints) keypoint_positions_.emplace_back(k.pt.x + crop.x, k.pt.y + crop.y);
}

double AnchorTemplate::sharpness(const cv::Mat& patch) const {
  cv::Mat gx, gy;
  cv::Sobel(patch, gx, CV_32F, 1, 0);
  cv::Sobel(patch, gy, CV_32F, 0, 1);
  return cv::mean(gx.mul(gx) + gy.mul(gy), support_mask_)[0];
}

const AnchorTemplate::Blurred& AnchorTemplate::matchingBlur(const cv::Mat& warped) const {
  const double target = std::max(sharpness(warped), 1e-6);
  const Blurred* best = &blurred_.front();
  for (const auto& b : blurred_)
    if (std::abs(std::log(b.sharpness / target)) < std::abs(std::log(best->sharpness / target)))
      best = &b;
  return *best;
}

Registration AnchorTemplate::registerTo(const FramePyramid& frame, const cv::Matx33d& guess,
                                        const cv::Mat& mask, int max_level) const {
  const int levels = max_level < 0 ? params_.max_level : std::min(max_level, params_.max_level);
  Registration first = registerOnce(frame, guess, mask, levels);
  if (!first.ok || cornerShift(guess, first.h, quad_) < 1.0) return first;
  Registration second = registerOnce(frame, first.h, mask, levels);
  return second.ok ? second : first;
}

Registration AnchorTemplate::registerOnce(const FramePyramid& frame, const cv::Matx33d& guess,
                                          const cv::Mat& mask, int max_level) const {
  Registration result;
  result.corners = static_cast<int>(template_corners_.size());
  result.frame_points.assign(template_corners_.size(), cv::Point2f());
  result.measured.assign(template_corners_.size(), 0);
  result.inlier.assign(template_corners_.size(), 0);
  const cv::Matx33d g = guess * template_to_reference_;  // template -> frame level 0
  const cv::Point2d centre(patch_.cols / 2.0, patch_.rows / 2.0);
  const double s = localScale(g, centre);
  if (!(s > 1e-3) || !std::isfinite(s)) return result;
  int level = 0;
  while (level + 1 < frame.levelCount() && s / (1 << level) > kMaxLevelScale) ++level;
  const double f = 1.0 / (1 << level);
  const cv::Matx33d m = cv::Matx33d(f, 0, 0, 0, f, 0, 0, 0, 1) * g;  // template -> level
  const cv::Mat& source = frame.image(level);

  // Which corners the frame shows (with room for their window), and a gain / bias correction
  // from the support's pixels that it shows.
  std::vector<uchar> usable(template_corners_.size(), 0);
  const double window_margin = params_.window.width / 2.0 * s * f;
  for (size_t j = 0; j < template_corners_.size(); ++j) {
    usable[j] = inside(applyHomography(m, cv::Point2d(template_corners_[j])), source.size(),
                       window_margin);
    result.visible += usable[j];
    if (usable[j] && !mask.empty()) {
      const cv::Point2d p = applyHomography(g, cv::Point2d(template_corners_[j]));
      const cv::Point ip(cvRound(p.x), cvRound(p.y));
      if (cv::Rect(0, 0, mask.cols, mask.rows).contains(ip) && mask.at<uchar>(ip)) usable[j] = 0;
    }
  }
  if (result.visible < minCorners(spec_.model)) return result;
  cv::Mat warped;
  cv::warpPerspective(source, warped, m, patch_.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                      cv::BORDER_REPLICATE);
  // Appearance: over the whole visible support, and per cell of a 4 x 4 grid, so that a region
  // half under an instrument still shows its other half matching well.
  Moments all;
  std::array<Moments, kCells * kCells> cells{};
  for (int y = 0; y < patch_.rows; y += kGainGridStepPx)
    for (int x = 0; x < patch_.cols; x += kGainGridStepPx) {
      if (!support_mask_.at<uchar>(y, x)) continue;
      if (!inside(applyHomography(m, cv::Point2d(x, y)), source.size(), 0)) continue;
      const double a = patch_.at<uchar>(y, x), b = warped.at<uchar>(y, x);
      all.add(a, b);
      cells[(y * kCells / patch_.rows) * kCells + x * kCells / patch_.cols].add(a, b);
    }
  if (all.n < 16) return result;
  const double mt = all.meanA(), mw = all.meanB(), vt = all.varA(), vw = all.varB();
  if (vw < 4.0 || vt < 4.0) return result;  // a featureless patch (covered, or blown out)
  result.ncc = all.ncc();
  int textured = 0, clear = 0;
  for (const auto& c : cells) {
    if (c.n < 12 || c.varA() < kMinCellVariance) continue;
    ++textured;
    clear += c.ncc() >= kClearCellNcc;
  }
  result.clear_fraction = textured ? static_cast<double>(clear) / textured : 0.0;
  const double gain = std::clamp(std::sqrt(vt / vw), 0.3, 3.0);
  warped.convertTo(warped, CV_8U, gain, mt - gain * mw);

  const std::vector<cv::Mat>& patch_pyramid = matchingBlur(warped).pyramid;
  std::vector<cv::Mat> warped_pyramid;
  cv::buildOpticalFlowPyramid(warped, warped_pyramid, params_.window, max_level, true,
                              cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, false);
  const int levels = std::min<int>(patch_pyramid.size(), warped_pyramid.size()) / 2 - 1;
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.01);
  std::vector<cv::Point2f> found, back;
  std::vector<uchar> st_fwd, st_bwd;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(patch_pyramid, warped_pyramid, template_corners_, found, st_fwd, err,
                           params_.window, levels, criteria);
  back = template_corners_;
  cv::calcOpticalFlowPyrLK(warped_pyramid, patch_pyramid, found, back, st_bwd, err,
                           params_.window, levels, criteria, cv::OPTFLOW_USE_INITIAL_FLOW);

  const double max_shift = params_.window.width / 2.0 * (1 << levels);
  std::vector<cv::Point2f> src, dst;
  std::vector<int> index;
  for (size_t j = 0; j < template_corners_.size(); ++j) {
    if (!usable[j] || !st_fwd[j] || !st_bwd[j]) continue;
    if (cv::norm(back[j] - template_corners_[j]) > params_.max_fb_px) continue;
    if (cv::norm(found[j] - template_corners_[j]) > max_shift) continue;
    src.push_back(corners_[j]);
    dst.emplace_back(applyHomography(template_to_reference_, cv::Point2d(found[j])));
    index.push_back(static_cast<int>(j));
  }
  // With few corners left (an instrument over most of them) a full homography correction is
  // poorly constrained on the hidden side; the guess already carries the perspective, so the
  // correction falls back to a similarity.
  const MotionModel correction = spec_.model == MotionModel::kHomography &&
                                         static_cast<int>(src.size()) < kMinForHomography
                                     ? MotionModel::kSimilarity
                                     : spec_.model;
  const ModelFit fit = fitModel(correction, src, dst, params_.fit_threshold_px / template_scale_);
  if (!fit.ok) return result;
  result.ok = true;
  result.h = normalizeHomography(guess * fit.h);
  result.inliers = fit.inlier_count;
  result.rms_px = fit.rms_px * template_scale_;
  for (size_t k = 0; k < index.size(); ++k) {
    const int j = index[k];
    result.frame_points[j] = cv::Point2f(applyHomography(guess, cv::Point2d(dst[k])));
    result.measured[j] = 1;
    result.inlier[j] = fit.inliers[k];
  }
  return result;
}

}  // namespace lapar
