#include "bench/eval_anchors_scenes.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "app/synth/synth_scene.h"
#include "media/error.h"
#include "media/geometry.h"
#include "tracking/anchor/anchor_geometry.h"

namespace lapar {
namespace {

cv::Mat polygonMask(const std::vector<std::vector<cv::Point2d>>& polygons, cv::Size size) {
  cv::Mat mask = cv::Mat::zeros(size, CV_8U);
  for (const auto& poly : polygons) {
    std::vector<cv::Point> pts;
    for (const auto& p : poly) pts.emplace_back(cvRound(p.x * 16), cvRound(p.y * 16));
    cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{pts}, 255, cv::LINE_8, 4);
  }
  return mask;
}

// Instruments as dark, striped metal: textured, so that flow finds features on them.
void drawOccluders(cv::Mat& bgr, const cv::Mat& mask) {
  const cv::Rect box = cv::boundingRect(mask);
  for (int y = box.y; y < box.y + box.height; ++y)
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (!mask.at<uchar>(y, x)) continue;
      const double v = 60 + 28 * std::sin((x * 0.8 + y * 0.6) / 5.0) +
                       14 * std::sin((x * 0.3 - y * 0.9) / 2.3);
      bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(v + 6),
                                          cv::saturate_cast<uchar>(v + 3),
                                          cv::saturate_cast<uchar>(v));
    }
}

void addNoise(cv::Mat& bgr, double sigma, cv::RNG& rng) {
  if (sigma <= 0) return;
  cv::Mat noise(bgr.size(), CV_16SC3);
  rng.fill(noise, cv::RNG::NORMAL, 0, sigma);
  cv::add(bgr, noise, bgr, cv::noArray(), CV_8UC3);
}

std::vector<cv::Point2d> mappedOutline(const cv::Matx33d& h, const AnchorSpec& spec) {
  return mapPoints(h, spec.region.outline);
}

AnchorTruth truthFor(const cv::Matx33d& h, const AnchorSpec& spec, cv::Size size,
                     const cv::Mat& occluder_mask) {
  AnchorTruth t;
  t.h = h;
  const std::vector<cv::Point2d> outline = mappedOutline(h, spec);
  t.inside = fractionInside(outline, size);
  t.occluded = occluder_mask.empty() ? 0.0 : occludedFraction(outline, occluder_mask);
  return t;
}

class WarpedSequence final : public EvalSequence {
 public:
  explicit WarpedSequence(WarpedOptions o) : o_(std::move(o)), rng_(o_.seed) {
    name_ = o_.name;
    group_ = o_.group;
    fps_ = o_.fps;
    h0_ = cameraHomography(o_.camera(0.0), o_.size);
    cv::Mat mask;
    first_ = render(0, &mask);
    anchors_ = pickAnchors(first_.frame.image, o_.anchors, o_.radius_px, 2.5 * o_.radius_px,
                           mask);
    if (o_.speculars) {
      // Highlights near the anchors from the first frame on: the reference shows them too.
      std::vector<cv::Point2d> points;
      for (const auto& a : anchors_) points.push_back(a.region.point);
      speculars_ = makeSpeculars(points, o_.radius_px, o_.size, o_.seed);
      rng_ = cv::RNG(o_.seed);
      first_ = render(0, &mask);
    }
    reference_ = first_.frame.image.clone();
    first_.truth = truths(0, first_.frame.image.size(), mask);
  }
  int frameCount() const override { return o_.frames; }

  std::optional<EvalFrame> next() override {
    if (k_ >= o_.frames) return std::nullopt;
    EvalFrame f;
    if (k_ == 0) {
      f = first_;
      f.truth = truths(0, o_.size, first_mask_);
    } else {
      cv::Mat mask;
      f = render(k_, &mask);
      f.truth = truths(k_, o_.size, mask);
    }
    ++k_;
    return f;
  }

 private:
  cv::Matx33d truthH(int k) const {
    return cameraHomography(o_.camera(k / o_.fps), o_.size) * h0_.inv();
  }
  std::vector<AnchorTruth> truths(int k, cv::Size size, const cv::Mat& mask) const {
    std::vector<AnchorTruth> out;
    for (const auto& a : anchors_) {
      const cv::Matx33d h = pointTruth(k, a.region.point);
      out.push_back(truthFor(h, a, size, mask));
      const cv::Point2d p = applyHomography(h, a.region.point);
      out.back().centre_inside =
          p.x >= 0 && p.y >= 0 && p.x <= size.width - 1 && p.y <= size.height - 1;
    }
    return out;
  }
  // The camera's homography, moved so that the anchor's point lands where the deformed tissue
  // shows it.
  cv::Matx33d pointTruth(int k, const cv::Point2d& point) const {
    const cv::Matx33d h = truthH(k);
    if (!o_.breathing.active()) return h;
    const double t = k / o_.fps;
    const cv::Matx33d texture_to_frame = cameraHomography(o_.camera(t), o_.size);
    const cv::Point2d u0 = applyHomography(h0_.inv(), point);
    const cv::Point2d shown =
        applyHomography(texture_to_frame, o_.breathing.shownAt(u0, t));
    const cv::Point2d rigid = applyHomography(h, point);
    return translation(shown.x - rigid.x, shown.y - rigid.y) * h;
  }
  cv::Mat tissueAt(double t) const {
    auto at = [this](double s) { return cameraHomography(o_.camera(s), o_.size); };
    auto view = [&](double s) {
      return viewTexture(o_.texture, at(s), o_.breathing, s, o_.size, o_.mirror_texture);
    };
    if (!o_.motion_blur) return view(t);
    return motionBlurred(view, at, t, 0.5 / o_.fps, o_.size);
  }
  double exposureAt(int k) const {
    if (o_.exposure_jitter <= 0) return 1.0;
    // Auto-exposure hunting: a random level per frame, a little smoothed.
    auto level = [&](int i) { return cv::RNG(o_.seed * 7919 + 13 * i).gaussian(1.0); };
    return 1.0 + o_.exposure_jitter * std::clamp(0.7 * level(k) + 0.3 * level(k - 1), -2.0, 2.0);
  }
  EvalFrame render(int k, cv::Mat* mask_out) {
    const double t = k / o_.fps;
    EvalFrame f;
    // Beyond the texture: the dark box floor (a mirrored texture would hold copies of anchors).
    f.frame.image = tissueAt(t);
    cv::Mat mask;
    if (o_.occluders) {
      std::vector<cv::Point2d> points;
      const cv::Matx33d th = k == 0 ? cv::Matx33d::eye() : truthH(k);
      for (const auto& a : anchors_) points.push_back(applyHomography(th, a.region.point));
      mask = polygonMask(o_.occluders(t, points), o_.size);
      drawOccluders(f.frame.image, mask);
    }
    if (k == 0) first_mask_ = mask;
    const double sigma = o_.blur_sigma ? o_.blur_sigma(t) : 0.0;
    if (sigma > 0.3) cv::GaussianBlur(f.frame.image, f.frame.image, cv::Size(), sigma);
    const double gain = (o_.gain ? o_.gain(t) : 1.0) * exposureAt(k);
    if (std::abs(gain - 1) > 1e-3) f.frame.image.convertTo(f.frame.image, -1, gain, 0);
    if (o_.vignette) applyVignette(f.frame.image, o_.vignette(t));
    // Highlights saturate the sensor whatever the exposure.
    paintSpeculars(f.frame.image, speculars_, t);
    addNoise(f.frame.image, o_.noise_sigma, rng_);
    f.frame.index = k;
    f.frame.pts_us = static_cast<int64_t>(std::llround(t * 1e6));
    *mask_out = mask;
    return f;
  }

  WarpedOptions o_;
  cv::RNG rng_;
  cv::Matx33d h0_;
  EvalFrame first_;
  cv::Mat first_mask_;
  std::vector<Specular> speculars_;
  int k_ = 0;
};

class StillSequence final : public EvalSequence {
 public:
  StillSequence(const std::string& name, const std::string& group, const cv::Mat& first,
                const cv::Mat& second, const cv::Matx33d& h, int frames, double radius_px)
      : second_(second), h_(h), frames_(frames) {
    name_ = name;
    group_ = group;
    reference_ = first.clone();
    for (const auto& a : pickAnchors(first, 12, radius_px, 2 * radius_px))
      if (fractionInside(mappedOutline(h, a), second.size()) > 0.999) anchors_.push_back(a);
    if (anchors_.size() > 6) anchors_.resize(6);
  }
  int frameCount() const override { return frames_; }
  std::optional<EvalFrame> next() override {
    if (k_ >= frames_) return std::nullopt;
    EvalFrame f;
    f.frame.image = second_.clone();
    addNoise(f.frame.image, 2.0, rng_);
    f.frame.index = k_;
    f.frame.pts_us = static_cast<int64_t>(std::llround(k_ / fps_ * 1e6));
    for (const auto& a : anchors_) f.truth.push_back(truthFor(h_, a, second_.size(), {}));
    ++k_;
    return f;
  }

 private:
  cv::Mat second_;
  cv::Matx33d h_;
  int frames_;
  int k_ = 0;
  cv::RNG rng_{7};
};

std::vector<cv::Matx33d> readSynthTruth(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot read the truth CSV");
  std::string line;
  std::getline(in, line);  // header
  std::vector<cv::Matx33d> out;
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::string cell;
    std::vector<double> v;
    while (std::getline(s, cell, ',')) v.push_back(cell.empty() ? 0.0 : std::stod(cell));
    if (v.size() < 11) throw Error(path + ": short row");
    cv::Matx33d h;
    for (int i = 0; i < 9; ++i) h.val[i] = v[2 + i];
    out.push_back(h);
  }
  return out;
}

class SynthSequence final : public EvalSequence {
 public:
  SynthSequence(const std::string& name, const std::string& group, const std::string& video,
                const std::string& truth_csv, std::shared_ptr<const SynthScene> scene,
                int anchors, double radius_px)
      : scene_(std::move(scene)), plate_to_frame_(readSynthTruth(truth_csv)) {
    name_ = name;
    group_ = group;
    source_ = openFrameSource(video);
    fps_ = scene_->options().frame_rate.toDouble();
    auto first = source_->read();
    if (!first) throw Error(video + ": no frames");
    first_ = *first;
    reference_ = first_.image.clone();
    anchors_ = pickAnchors(reference_, anchors, radius_px, 2.5 * radius_px, toolMask(0));
  }
  int frameCount() const override { return static_cast<int>(plate_to_frame_.size()); }
  std::optional<EvalFrame> next() override {
    std::optional<Frame> frame;
    if (k_ == 0)
      frame = first_;
    else
      frame = source_->read();
    if (!frame || k_ >= frameCount()) return std::nullopt;
    EvalFrame f;
    f.frame = *frame;
    const cv::Matx33d h = plate_to_frame_[k_] * plate_to_frame_[0].inv();
    const cv::Mat mask = toolMask(k_);
    for (const auto& a : anchors_) f.truth.push_back(truthFor(h, a, frame->image.size(), mask));
    ++k_;
    return f;
  }

 private:
  cv::Mat toolMask(int k) const {
    const cv::Size size(scene_->options().width, scene_->options().height);
    cv::Mat mask = cv::Mat::zeros(size, CV_8U);
    const DrawList tools = scene_->toolDrawList(scene_->sample(scene_->frameTime(k)));
    for (const auto& item : tools.items) {
      const auto* quad = std::get_if<QuadItem>(&item);
      if (!quad) continue;
      std::vector<cv::Point> pts;
      for (const auto& c : quad->corners) pts.emplace_back(cvRound(c.x * 16), cvRound(c.y * 16));
      cv::fillConvexPoly(mask, pts, 255, cv::LINE_8, 4);
    }
    return mask;
  }

  std::shared_ptr<const SynthScene> scene_;
  std::vector<cv::Matx33d> plate_to_frame_;
  std::unique_ptr<FrameSource> source_;
  Frame first_;
  int k_ = 0;
};

}  // namespace

double occludedFraction(const std::vector<cv::Point2d>& outline, const cv::Mat& mask) {
  if (mask.empty()) return 0.0;
  const cv::Rect box = cv::Rect(boundingBox(outline)) & cv::Rect(0, 0, mask.cols, mask.rows);
  if (box.empty()) return 0.0;
  cv::Mat region = cv::Mat::zeros(box.size(), CV_8U);
  std::vector<cv::Point> pts;
  for (const auto& p : outline) pts.emplace_back(cvRound(p.x - box.x), cvRound(p.y - box.y));
  cv::fillPoly(region, std::vector<std::vector<cv::Point>>{pts}, 255);
  const int area = cv::countNonZero(region);
  if (area == 0) return 0.0;
  cv::Mat both;
  cv::bitwise_and(region, mask(box), both);
  return static_cast<double>(cv::countNonZero(both)) / area;
}

std::vector<AnchorSpec> pickAnchors(const cv::Mat& bgr, int count, double radius_px,
                                    double border_px, const cv::Mat& exclude) {
  cv::Mat grey, eig, score;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::cornerMinEigenVal(grey, eig, 3);
  cv::threshold(eig, eig, 0.002, 1.0, cv::THRESH_BINARY);  // count corner-like pixels
  const int k = static_cast<int>(2 * radius_px) | 1;
  cv::boxFilter(eig, score, -1, cv::Size(k, k));
  struct Candidate {
    cv::Point2d p;
    double score;
  };
  std::vector<Candidate> candidates;
  const double step = radius_px / 2;
  for (double y = border_px; y <= bgr.rows - border_px; y += step)
    for (double x = border_px; x <= bgr.cols - border_px; x += step) {
      if (!exclude.empty()) {
        const cv::Rect box(cvRound(x - radius_px), cvRound(y - radius_px), k, k);
        if (cv::countNonZero(exclude(box & cv::Rect(0, 0, exclude.cols, exclude.rows))) > 0)
          continue;
      }
      candidates.push_back({{x, y}, score.at<float>(cvRound(y), cvRound(x))});
    }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  // The best candidate of each cell of a grid with about `count` cells, so that anchors spread
  // over the picture, then the next best anywhere, all at least 4 radii apart.
  const int cols = std::max(1, static_cast<int>(std::ceil(std::sqrt(count * 16.0 / 9))));
  const int rows = std::max(1, (count + cols - 1) / cols);
  auto cellOf = [&](const cv::Point2d& p) {
    return std::min(rows - 1, static_cast<int>(p.y * rows / bgr.rows)) * cols +
           std::min(cols - 1, static_cast<int>(p.x * cols / bgr.cols));
  };
  std::vector<AnchorSpec> out;
  std::vector<int> used;
  auto take = [&](const Candidate& c) {
    const bool far = std::all_of(out.begin(), out.end(), [&](const AnchorSpec& a) {
      return cv::norm(a.region.point - c.p) > 4 * radius_px;
    });
    if (!far || static_cast<int>(out.size()) >= count) return;
    AnchorSpec spec;
    spec.id = "a" + std::to_string(out.size());
    spec.region = pointRegion(c.p, radius_px);
    out.push_back(spec);
    used.push_back(cellOf(c.p));
  };
  for (const auto& c : candidates)
    if (std::find(used.begin(), used.end(), cellOf(c.p)) == used.end()) take(c);
  for (const auto& c : candidates) take(c);
  return out;
}

cv::Matx33d cameraHomography(const CameraState& c, cv::Size frame) {
  const double cx = (frame.width - 1) / 2.0, cy = (frame.height - 1) / 2.0;
  const double co = std::cos(c.roll_rad), si = std::sin(c.roll_rad);
  const cv::Matx33d to_centre(1, 0, -c.centre.x, 0, 1, -c.centre.y, 0, 0, 1);
  const cv::Matx33d rotate_scale(c.zoom * co, -c.zoom * si, 0, c.zoom * si, c.zoom * co, 0, 0, 0,
                                 1);
  const cv::Matx33d tilt(1, 0, 0, 0, 1, 0, c.perspective[0] / frame.width,
                         c.perspective[1] / frame.height, 1);
  const cv::Matx33d to_frame(1, 0, cx, 0, 1, cy, 0, 0, 1);
  return to_frame * tilt * rotate_scale * to_centre;
}

std::unique_ptr<EvalSequence> makeWarpedSequence(WarpedOptions options) {
  return std::make_unique<WarpedSequence>(std::move(options));
}

std::unique_ptr<EvalSequence> makeStillSequence(const std::string& name, const std::string& group,
                                                const cv::Mat& first, const cv::Mat& second,
                                                const cv::Matx33d& first_to_second, int frames,
                                                double radius_px) {
  return std::make_unique<StillSequence>(name, group, first, second, first_to_second, frames,
                                         radius_px);
}

std::unique_ptr<EvalSequence> makeSynthSequence(const std::string& name, const std::string& group,
                                                const std::string& video,
                                                const std::string& truth_csv,
                                                std::shared_ptr<const SynthScene> scene,
                                                int anchors, double radius_px) {
  return std::make_unique<SynthSequence>(name, group, video, truth_csv, std::move(scene), anchors,
                                         radius_px);
}

}  // namespace lapar
