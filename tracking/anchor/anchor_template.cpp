#include "tracking/anchor/anchor_template.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <tuple>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "media/error.h"
#include "media/geometry.h"
#include "tracking/anchor/anchor_geometry.h"

namespace lapar {
namespace {

constexpr int kGainGridStepPx = 3;
constexpr int kCells = 4;
constexpr double kMinCellVariance = 16.0;  // cells flatter than this say nothing
constexpr double kClearCellNcc = 0.85;
constexpr int kMinForHomography = 24;  // measured corners for a homography correction
constexpr size_t kMaxScales = 3;
constexpr double kMinScaleExtentPx = 40;  // a coarser scale keeps the support at least this big
constexpr double kMinTemplateScale = 0.6;  // frame pixels per template pixel before going coarser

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
  void merge(const Moments& o) {
    sa += o.sa, saa += o.saa, sb += o.sb, sbb += o.sbb, sab += o.sab, n += o.n;
  }
};

// frame -> template intensity (gain, bias) that matches the means and spreads of `m`.
std::pair<double, double> exposureOf(const Moments& m) {
  const double gain = std::clamp(std::sqrt(m.varA() / m.varB()), 0.3, 3.0);
  return {gain, m.meanA() - gain * m.meanB()};
}
constexpr double kMaxLevelScale = 1.5;  // sample the frame level whose scale is closest to 1

// frame -> template intensity mapping (gain, bias) matching means and spreads, refitted on the
// samples it explains: a dark instrument over part of the region must not set the exposure of
// the rest.
std::pair<double, double> robustGain(const std::vector<cv::Point2f>& samples, double mt,
                                     double mw, double vt, double vw) {
  double gain = std::clamp(std::sqrt(vt / vw), 0.3, 3.0), bias = mt - gain * mw;
  std::vector<float> residual(samples.size());
  for (int round = 0; round < 3; ++round) {
    for (size_t i = 0; i < samples.size(); ++i)
      residual[i] = std::abs(samples[i].x - static_cast<float>(gain * samples[i].y + bias));
    std::vector<float> sorted = residual;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double cut = std::max(6.0, 2.5 * 1.4826 * sorted[sorted.size() / 2]);
    Moments in;
    for (size_t i = 0; i < samples.size(); ++i)
      if (residual[i] <= cut) in.add(samples[i].x, samples[i].y);
    if (in.n < 16 || in.varB() < 4.0 || in.varA() < 4.0) break;
    std::tie(gain, bias) = exposureOf(in);
  }
  return {gain, bias};
}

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

bool finitePoint(const cv::Point2f& p) { return std::isfinite(p.x) && std::isfinite(p.y); }

bool inside(const cv::Point2d& p, cv::Size size, double margin) {
  return p.x >= margin && p.y >= margin && p.x <= size.width - 1 - margin &&
         p.y <= size.height - 1 - margin;
}

// The corners (template pixels `corners`, reference pixels `reference_corners`) that LK
// follows from the template's pyramid into the warped frame's and back to where they started,
// within the window's reach: reference positions (src) and where the frame shows them, in
// reference pixels (dst), with each one's corner index.
struct CornerMatches {
  std::vector<cv::Point2f> src, dst;
  std::vector<int> index;
};

CornerMatches trackCorners(const std::vector<cv::Point2f>& corners,
                           const cv::Matx33d& to_reference,
                           const std::vector<cv::Point2f>& reference_corners,
                           const std::vector<cv::Mat>& patch_pyramid, const cv::Mat& warped,
                           const std::vector<uchar>& usable, int max_level,
                           const TemplateParams& params) {
  std::vector<cv::Mat> warped_pyramid;
  cv::buildOpticalFlowPyramid(warped, warped_pyramid, params.window, max_level, true,
                              cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, false);
  const int levels = std::min<int>(patch_pyramid.size(), warped_pyramid.size()) / 2 - 1;
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.01);
  std::vector<cv::Point2f> found, back;
  std::vector<uchar> st_fwd, st_bwd;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(patch_pyramid, warped_pyramid, corners, found, st_fwd, err,
                           params.window, levels, criteria);
  back = corners;
  cv::calcOpticalFlowPyrLK(warped_pyramid, patch_pyramid, found, back, st_bwd, err,
                           params.window, levels, criteria, cv::OPTFLOW_USE_INITIAL_FLOW);

  const double max_shift = params.window.width / 2.0 * (1 << levels);
  CornerMatches m;
  for (size_t j = 0; j < reference_corners.size(); ++j) {
    if (!usable[j] || !st_fwd[j] || !st_bwd[j] || !finitePoint(found[j])) continue;
    if (!(cv::norm(back[j] - corners[j]) <= params.max_fb_px)) continue;
    if (cv::norm(found[j] - corners[j]) > max_shift) continue;
    m.src.push_back(reference_corners[j]);
    m.dst.emplace_back(applyHomography(to_reference, cv::Point2d(found[j])));
    m.index.push_back(static_cast<int>(j));
  }
  return m;
}

// The variance a cell needs to count as textured: the absolute floor, or for a region flat
// everywhere (a blurred reference), a fraction of its median cell variance.
double cellTextureFloor(const std::array<Moments, kCells * kCells>& cells, double relative) {
  if (relative <= 0) return kMinCellVariance;
  std::vector<double> variances;
  for (const auto& c : cells)
    if (c.n >= 12) variances.push_back(c.varA());
  if (variances.empty()) return kMinCellVariance;
  std::nth_element(variances.begin(), variances.begin() + variances.size() / 2, variances.end());
  return std::min(kMinCellVariance,
                  std::max(1.0, relative * variances[variances.size() / 2]));
}

// Removes the points that lie on a non-zero pixel of `mask`.
template <typename P>
void dropMasked(std::vector<P>& points, const cv::Mat& mask) {
  std::erase_if(points, [&](const P& p) { return onMask(mask, cv::Point2d(p.x, p.y)); });
}

}  // namespace

void fillGlare(cv::Mat& grey, const cv::Mat& glare) {
  if (glare.empty() || cv::countNonZero(glare) == 0) return;
  // Normalised convolution: the glare takes the smooth average of the tissue round it, so that
  // its edges give LK no gradient at any pyramid level. The average is wide and smooth, so it is
  // computed on a copy shrunk to a few pixels per sigma and interpolated back.
  const double sigma = std::max(4.0, 0.05 * std::max(grey.cols, grey.rows));
  const double shrink = std::max(1.0, sigma / 2.0);
  const cv::Size small_size(std::max(1, cvRound(grey.cols / shrink)),
                            std::max(1, cvRound(grey.rows / shrink)));
  cv::Mat valid, weights, values;
  cv::bitwise_not(glare, valid);
  valid.convertTo(weights, CV_32F, 1.0 / 255);
  grey.convertTo(values, CV_32F);
  values = values.mul(weights);
  cv::Mat small_values, small_weights;
  cv::resize(values, small_values, small_size, 0, 0, cv::INTER_AREA);
  cv::resize(weights, small_weights, small_size, 0, 0, cv::INTER_AREA);
  const double small_sigma = sigma * small_size.width / grey.cols;
  cv::GaussianBlur(small_values, small_values, cv::Size(), small_sigma);
  cv::GaussianBlur(small_weights, small_weights, cv::Size(), small_sigma);
  cv::resize(small_values, values, grey.size(), 0, 0, cv::INTER_LINEAR);
  cv::resize(small_weights, weights, grey.size(), 0, 0, cv::INTER_LINEAR);
  const double fallback = cv::mean(grey, valid)[0];
  for (int y = 0; y < grey.rows; ++y) {
    const uchar* g = glare.ptr<uchar>(y);
    const float* w = weights.ptr<float>(y);
    const float* v = values.ptr<float>(y);
    uchar* out = grey.ptr<uchar>(y);
    for (int x = 0; x < grey.cols; ++x)
      if (g[x]) out[x] = cv::saturate_cast<uchar>(w[x] > 1e-3f ? v[x] / w[x] : fallback);
  }
}

cv::Mat glareMask(const cv::Mat& grey, int level, int margin_px) {
  cv::Mat mask;
  cv::threshold(grey, mask, level - 0.5, 255, cv::THRESH_BINARY);
  if (margin_px > 0 && cv::countNonZero(mask) > 0)
    cv::dilate(mask, mask,
               cv::getStructuringElement(cv::MORPH_ELLIPSE,
                                         cv::Size(2 * margin_px + 1, 2 * margin_px + 1)));
  return mask;
}

AnchorTemplate::AnchorTemplate(const AnchorSpec& spec, const cv::Mat& reference,
                               const TemplateParams& params)
    : spec_(spec), params_(params), reference_size_(reference.size()) {
  CV_Assert(reference.type() == CV_8UC1);
  support_ = grownToAtLeast(spec.region, params.min_support_px);
  const cv::Rect2d box = boundingBox(support_);
  quad_ = boxCorners(box);
  // Halving scales while the support keeps some size: down to 1/4 of the finest.
  const double finest = std::min(1.0, params.max_template_px / std::max(box.width, box.height));
  for (double t = finest; scales_.size() < kMaxScales; t /= 2) {
    if (!scales_.empty() && std::min(box.width, box.height) * t < kMinScaleExtentPx) break;
    scales_.push_back(makeScale(reference, t));
  }
  detectCorners();
  computeDescriptors(reference);
}

AnchorTemplate::Scale AnchorTemplate::makeScale(const cv::Mat& reference, double t) const {
  Scale sc;
  sc.t = t;
  const cv::Rect2d box = boundingBox(support_);
  const int margin = params_.window.width + 4;
  const double ox = std::floor(box.x - margin / t), oy = std::floor(box.y - margin / t);
  sc.to_reference = {1 / t, 0, ox, 0, 1 / t, oy, 0, 0, 1};
  const cv::Size size(static_cast<int>(std::ceil(box.width * t)) + 2 * margin + 1,
                      static_cast<int>(std::ceil(box.height * t)) + 2 * margin + 1);
  // Blurred into its own buffer: `source = reference` would share the caller's pixels, and
  // GaussianBlur would write over its reference frame (a video's Y plane, say).
  cv::Mat source;
  if (t < 1)
    cv::GaussianBlur(reference, source, cv::Size(), 0.5 / t);  // no aliasing
  else
    source = reference;
  cv::warpAffine(source, sc.patch, cv::Mat(cv::Matx23d(1 / t, 0, ox, 0, 1 / t, oy)), size,
                 cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REFLECT_101);
  sc.support_mask = cv::Mat::zeros(size, CV_8U);
  cv::fillPoly(sc.support_mask,
               std::vector<std::vector<cv::Point>>{toIntPolygon(sc.to_reference.inv(), support_)},
               255);
  sc.glare = glareMask(sc.patch, params_.glare_level, params_.glare_margin_px);
  // The patch is sampled for appearance with glare left out; its pyramids see no glare edges.
  cv::Mat filled = sc.patch.clone();
  fillGlare(filled, sc.glare);
  for (const double sigma : params_.blur_levels_px) {
    Blurred b;
    cv::Mat blurred;  // a new buffer: blurring into a header of patch would blur the patch
    if (sigma > 0)
      cv::GaussianBlur(filled, blurred, cv::Size(), sigma);
    else
      blurred = filled;
    b.sharpness = sharpness(blurred, sc.support_mask);
    cv::buildOpticalFlowPyramid(blurred, b.pyramid, params_.window, params_.max_level, true,
                                cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, false);
    sc.blurred.push_back(std::move(b));
  }
  return sc;
}

void AnchorTemplate::detectCorners() {
  const cv::Mat& patch = scales_.front().patch;
  std::vector<cv::Point2f> picked;
  cv::Mat mask;
  cv::erode(scales_.front().support_mask, mask, cv::Mat(), cv::Point(-1, -1), 2);
  // No corner whose LK window reaches glare: its edge moves with the light, not the tissue.
  mask.setTo(0, glareMask(scales_.front().patch, params_.glare_level,
                          params_.glare_margin_px + params_.window.width / 2));
  const double area = cv::countNonZero(mask);
  const double min_distance = std::clamp(std::sqrt(area / (params_.max_corners * 2.0)), 3.0, 12.0);
  // Candidates down to a weak response, then taken round-robin from a 4 x 4 grid (strongest
  // first in each cell): features spread over the region, so that an instrument over the
  // most textured part does not take all of them away.
  std::vector<cv::Point2f> candidates;
  cv::goodFeaturesToTrack(patch, candidates, params_.max_corners * 4, 0.002, min_distance, mask,
                          3);
  std::array<std::vector<cv::Point2f>, kCells * kCells> cells;
  for (const auto& c : candidates)
    cells[std::min(kCells - 1, static_cast<int>(c.y * kCells / patch.rows)) * kCells +
          std::min(kCells - 1, static_cast<int>(c.x * kCells / patch.cols))]
        .push_back(c);
  for (size_t rank = 0; static_cast<int>(picked.size()) < params_.max_corners; ++rank) {
    bool any = false;
    for (const auto& cell : cells) {
      if (rank >= cell.size()) continue;
      any = true;
      if (static_cast<int>(picked.size()) < params_.max_corners)
        picked.push_back(cell[rank]);
    }
    if (!any) break;
  }
  const int needed = minCorners(spec_.model);
  if (static_cast<int>(picked.size()) < needed)
    throw Error("anchor '" + spec_.id + "': too little texture inside the region (" +
                std::to_string(picked.size()) + " corner features, at least " +
                std::to_string(needed) + " needed); pick a textured spot or a larger region");
  // The same corners at every scale, so that a registration's per-corner results line up.
  for (const auto& c : picked)
    corners_.emplace_back(applyHomography(scales_.front().to_reference, cv::Point2d(c)));
  for (auto& sc : scales_) {
    const cv::Matx33d to_template = sc.to_reference.inv();
    for (const auto& c : corners_)
      sc.corners.emplace_back(applyHomography(to_template, cv::Point2d(c)));
  }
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
  // ORB's own pyramid spans 1.2^7 = 3.6x; a reference much sharper than the video (a plate
  // photo, a zoomed-in frame) is described at 1/3 and 1/9 of its size as well.
  int features = params_.acquire_features;
  for (double scale = 1.0; std::min(crop.width, crop.height) * scale >= 64; scale /= 3) {
    cv::Mat pixels = reference(crop), m = mask;
    if (scale < 1) {
      cv::resize(pixels, pixels, cv::Size(), scale, scale, cv::INTER_AREA);
      cv::resize(mask, m, pixels.size(), 0, 0, cv::INTER_NEAREST);
    }
    auto orb = cv::ORB::create(features, 1.2f, 8, 31, 0, 2, cv::ORB::HARRIS_SCORE, 31, 10);
    std::vector<cv::KeyPoint> keypoints;
    cv::Mat descriptors;
    orb->detectAndCompute(pixels, m, keypoints, descriptors);
    if (descriptors.empty()) break;
    for (const auto& k : keypoints)  // pixel centres through the resize
      keypoint_positions_.emplace_back((k.pt.x + 0.5) / scale - 0.5 + crop.x,
                                       (k.pt.y + 0.5) / scale - 0.5 + crop.y);
    descriptors_.push_back(descriptors);
    features = std::max(50, features / 2);
  }
}

double AnchorTemplate::sharpness(const cv::Mat& patch, const cv::Mat& mask) const {
  cv::Mat gx, gy;
  cv::Sobel(patch, gx, CV_32F, 1, 0);
  cv::Sobel(patch, gy, CV_32F, 0, 1);
  return cv::mean(gx.mul(gx) + gy.mul(gy), mask)[0];
}

const AnchorTemplate::Blurred& AnchorTemplate::matchingBlur(const Scale& scale,
                                                            const cv::Mat& warped) const {
  const double target = std::max(sharpness(warped, scale.support_mask), 1e-6);
  const Blurred* best = &scale.blurred.front();
  for (const auto& b : scale.blurred)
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

// Where one registration samples the frame: the template scale on which the frame shows the
// region at about one pixel per pixel (or finer), then the frame's pyramid level that is not
// much finer than the template.
struct AnchorTemplate::View {
  const Scale* sc = nullptr;
  double s = 0;                // frame pixels per template pixel, at level 0
  cv::Matx33d g;               // template -> frame level 0
  double f = 1;                // level pixels per frame pixel
  cv::Matx33d m;               // template -> level
  const cv::Mat* source = nullptr;  // the level's image
};

std::optional<AnchorTemplate::View> AnchorTemplate::viewFor(const FramePyramid& frame,
                                                            const cv::Matx33d& guess) const {
  size_t k = 0;
  double s = localScale(guess * scales_[0].to_reference, {scales_[0].patch.cols / 2.0,
                                                          scales_[0].patch.rows / 2.0});
  if (!(s > 1e-3) || !std::isfinite(s)) return std::nullopt;
  while (k + 1 < scales_.size() && s < kMinTemplateScale) s *= scales_[k].t / scales_[k + 1].t, ++k;
  View v;
  v.sc = &scales_[k];
  v.s = s;
  v.g = guess * v.sc->to_reference;
  int level = 0;
  while (level + 1 < frame.levelCount() && s / (1 << level) > kMaxLevelScale) ++level;
  v.f = 1.0 / (1 << level);
  v.m = cv::Matx33d(v.f, 0, 0, 0, v.f, 0, 0, 0, 1) * v.g;
  v.source = &frame.image(level);
  return v;
}

// Per corner, whether the frame shows it with room for its window and `mask` leaves it out;
// result.visible counts the shown ones.
std::vector<uchar> AnchorTemplate::usableCorners(const View& v, const cv::Mat& mask,
                                                 Registration& result) const {
  const size_t n_corners = corners_.size();
  std::vector<uchar> usable(n_corners, 0);
  const double window_margin = params_.window.width / 2.0 * v.s * v.f;
  for (size_t j = 0; j < n_corners; ++j) {
    usable[j] = inside(applyHomography(v.m, cv::Point2d(v.sc->corners[j])), v.source->size(),
                       window_margin);
    result.visible += usable[j];
    if (usable[j] && onMask(mask, applyHomography(v.g, cv::Point2d(v.sc->corners[j]))))
      usable[j] = 0;
  }
  return usable;
}

// Where the support shows in the frame: the samples for exposure and appearance (template
// pixels, on a grid).
std::vector<cv::Point> AnchorTemplate::supportSamples(const View& v) const {
  const Scale& sc = *v.sc;
  std::vector<cv::Point> grid;
  for (int y = 0; y < sc.patch.rows; y += kGainGridStepPx)
    for (int x = 0; x < sc.patch.cols; x += kGainGridStepPx)
      if (sc.support_mask.at<uchar>(y, x) &&
          inside(applyHomography(v.m, cv::Point2d(x, y)), v.source->size(), 0))
        grid.emplace_back(x, y);
  return grid;
}

// A first exposure from all samples picks the template blur that matches the frame; the
// appearance is then compared with that template, over the whole support and per cell of a
// 4 x 4 grid (so that a region half under an instrument still shows its other half
// matching), and the cells that match set the final exposure. Sets result.ncc and
// clear_fraction and maps `warped` to the template's exposure; nullptr when the samples are
// featureless (covered?).
const AnchorTemplate::Blurred* AnchorTemplate::matchAppearance(
    const Scale& sc, const std::vector<cv::Point>& grid, cv::Mat& warped,
    Registration& result) const {
  const cv::Mat& patch = sc.patch;
  std::vector<cv::Point2f> samples;  // (template, frame) intensity pairs
  Moments sharp;
  for (const auto& q : grid) {
    samples.emplace_back(patch.at<uchar>(q), warped.at<uchar>(q));
    sharp.add(samples.back().x, samples.back().y);
  }
  if (sharp.varB() < 4.0 || sharp.varA() < 4.0) return nullptr;
  const auto [gain0, bias0] =
      robustGain(samples, sharp.meanA(), sharp.meanB(), sharp.varA(), sharp.varB());
  cv::Mat exposed;
  warped.convertTo(exposed, CV_8U, gain0, bias0);
  const Blurred& blur = matchingBlur(sc, exposed);
  const cv::Mat& blurred = blur.pyramid[0];
  Moments all;
  std::array<Moments, kCells * kCells> cells{};
  for (const auto& q : grid) {
    const double a = blurred.at<uchar>(q), b = warped.at<uchar>(q);
    all.add(a, b);
    cells[(q.y * kCells / patch.rows) * kCells + q.x * kCells / patch.cols].add(a, b);
  }
  result.ncc = all.ncc();
  int textured = 0, clear = 0;
  Moments matching;
  const double floor = cellTextureFloor(cells, params_.relative_texture);
  for (const auto& c : cells) {
    if (c.n < 12 || c.varA() < floor) continue;
    ++textured;
    if (c.ncc() < kClearCellNcc) continue;
    ++clear;
    matching.merge(c);
  }
  result.clear_fraction = textured ? static_cast<double>(clear) / textured : 0.0;
  if (clear >= 2 && matching.varB() >= 4.0) {
    const auto [gain, bias] = exposureOf(matching);
    warped.convertTo(warped, CV_8U, gain, bias);
  } else {
    warped = exposed;
  }
  return &blur;
}

// Leaves out the samples where the reference or the frame shows glare, and the corners whose
// window reaches glare in the frame; fills the frame's glare with the tissue round it.
void AnchorTemplate::excludeGlare(const Scale& sc, cv::Mat& warped,
                                  std::vector<cv::Point>& grid, std::vector<uchar>& usable) const {
  if (params_.glare_level > 255) return;
  dropMasked(grid, sc.glare);
  const cv::Mat frame_glare = glareMask(warped, params_.glare_level, params_.glare_margin_px);
  if (cv::countNonZero(frame_glare) == 0) return;
  dropMasked(grid, frame_glare);
  fillGlare(warped, frame_glare);
  cv::Mat near;
  cv::dilate(frame_glare, near,
             cv::getStructuringElement(cv::MORPH_RECT, params_.window));
  for (size_t j = 0; j < usable.size(); ++j)
    if (usable[j] && onMask(near, cv::Point2d(sc.corners[j]))) usable[j] = 0;
}

Registration AnchorTemplate::registerOnce(const FramePyramid& frame, const cv::Matx33d& guess,
                                          const cv::Mat& mask, int max_level) const {
  Registration result;
  const size_t n_corners = corners_.size();
  result.corners = static_cast<int>(n_corners);
  result.frame_points.assign(n_corners, cv::Point2f());
  result.measured.assign(n_corners, 0);
  result.inlier.assign(n_corners, 0);
  const std::optional<View> view = viewFor(frame, guess);
  if (!view) return result;
  const Scale& sc = *view->sc;

  // Which corners the frame shows (with room for their window), and a gain / bias correction
  // from the support's pixels that it shows.
  std::vector<uchar> usable = usableCorners(*view, mask, result);
  if (result.visible < minCorners(spec_.model)) return result;
  cv::Mat warped;
  cv::warpPerspective(*view->source, warped, view->m, sc.patch.size(),
                      cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  std::vector<cv::Point> grid = supportSamples(*view);
  excludeGlare(sc, warped, grid, usable);
  if (grid.size() < 16) return result;
  const Blurred* blur = matchAppearance(sc, grid, warped, result);
  if (!blur) return result;
  const CornerMatches matches =
      trackCorners(sc.corners, sc.to_reference, corners_, blur->pyramid, warped, usable,
                   max_level, params_);
  const std::vector<cv::Point2f>& src = matches.src;
  const std::vector<cv::Point2f>& dst = matches.dst;
  const std::vector<int>& index = matches.index;
  // With few corners left (an instrument over most of them) a full homography correction is
  // poorly constrained on the hidden side; the guess already carries the perspective, so the
  // correction falls back to a similarity.
  const MotionModel correction = spec_.model == MotionModel::kHomography &&
                                         static_cast<int>(src.size()) < kMinForHomography
                                     ? MotionModel::kSimilarity
                                     : spec_.model;
  const ModelFit fit = fitModel(correction, src, dst, params_.fit_threshold_px / sc.t);
  if (!fit.ok) return result;
  result.ok = true;
  result.h = normalizeHomography(guess * fit.h);
  result.inliers = fit.inlier_count;
  result.rms_px = fit.rms_px * sc.t;
  for (size_t i = 0; i < index.size(); ++i) {
    const int j = index[i];
    result.frame_points[j] = cv::Point2f(applyHomography(guess, cv::Point2d(dst[i])));
    result.measured[j] = 1;
    result.inlier[j] = fit.inliers[i];
  }
  return result;
}

}  // namespace lapar
