#include "tracking/anchor/anchor_baselines.h"

#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>
#include <opencv2/tracking.hpp>
#include <opencv2/video/tracking.hpp>

#include "media/error.h"
#include "tracking/anchor/anchor_geometry.h"

namespace lapar {
namespace {

double secondsSince(int64_t now_us, int64_t since_us) {
  return since_us == kNever ? 0.0 : (now_us - since_us) / 1e6;
}

cv::Mat bgrImage(const cv::Mat& image) {
  if (image.channels() == 3) return image;
  cv::Mat bgr;
  cv::cvtColor(image, bgr, image.channels() == 4 ? cv::COLOR_BGRA2BGR : cv::COLOR_GRAY2BGR);
  return bgr;
}

cv::Mat bgrImage(const Frame& frame) {
  return !frame.image.empty() ? bgrImage(frame.image) : bgrImage(frame.yuv.y);
}

std::vector<cv::Point2f> mappedOutline(const cv::Matx33d& h, const AnchorSpec& spec) {
  std::vector<cv::Point2f> out;
  for (const auto& p : mapPoints(h, spec.region.outline)) out.emplace_back(p);
  return out;
}

}  // namespace

// ---- ThesisPointTracker ----

struct ThesisPointTracker::Point {
  AnchorSpec spec;
  FramePyramid reference;
  bool started = false;
  cv::Point2f position;
  AnchorState state;
  int64_t first_us = kNever, last_good_us = kNever;
};

ThesisPointTracker::ThesisPointTracker() { params_.window = {21, 21}, params_.max_level = 4; }
ThesisPointTracker::~ThesisPointTracker() = default;

void ThesisPointTracker::addAnchor(const AnchorSpec& spec, const cv::Mat& reference) {
  for (const auto& p : points_)
    if (p->spec.id == spec.id) throw UsageError("duplicate anchor id '" + spec.id + "'");
  auto point = std::make_unique<Point>();
  point->spec = spec;
  point->reference.build(greyImage(reference).clone(), 0, 0, params_);
  point->position = cv::Point2f(spec.region.point);
  point->state.id = spec.id;
  points_.push_back(std::move(point));
}

void ThesisPointTracker::removeAnchor(const std::string& id) {
  std::erase_if(points_, [&](const auto& p) { return p->spec.id == id; });
}

std::vector<AnchorState> ThesisPointTracker::update(const Frame& frame, const cv::Mat&) {
  std::swap(previous_, current_);
  current_.build(frame, params_);
  std::vector<AnchorState> states;
  for (auto& p : points_) {
    if (p->first_us == kNever) p->first_us = frame.pts_us;
    AnchorState& s = p->state;
    // The first frame is found from the reference image (the frame the user clicked on).
    const FramePyramid* from = p->started ? &previous_ : &p->reference;
    const bool can_track = s.status != AnchorStatus::kLost && from->size() == current_.size();
    bool ok = false;
    if (can_track) {
      std::vector<cv::Point2f> in{p->position}, out;
      std::vector<uchar> status;
      std::vector<float> err;
      cv::calcOpticalFlowPyrLK(from->levels(), current_.levels(), in, out, status, err,
                               params_.window, params_.max_level);
      ok = status[0] && cv::Rect2f(0, 0, current_.size().width, current_.size().height)
                            .contains(out[0]);
      if (ok) p->position = out[0];
    }
    p->started = true;
    if (ok) {
      const cv::Point2d shift = cv::Point2d(p->position) - p->spec.region.point;
      s.status = AnchorStatus::kTracking;
      s.reference_to_frame = translation(shift.x, shift.y);
      s.confidence = 1.0;
      s.inliers = 1;
      p->last_good_us = frame.pts_us;
    } else {
      s.status = AnchorStatus::kLost;
      s.confidence = 0.0;
      s.inliers = 0;
    }
    s.time_since_good_s =
        ok ? 0.0 : secondsSince(frame.pts_us, p->last_good_us == kNever ? p->first_us
                                                                         : p->last_good_us);
    states.push_back(s);
  }
  return states;
}

std::vector<AnchorDebug> ThesisPointTracker::debug() const {
  std::vector<AnchorDebug> out;
  for (const auto& p : points_) {
    AnchorDebug d;
    d.id = p->spec.id;
    if (hasPose(p->state.status)) {
      d.region = mappedOutline(p->state.reference_to_frame, p->spec);
      d.features = {p->position};
      d.inlier = {1};
    }
    out.push_back(std::move(d));
  }
  return out;
}

// ---- OpenCvBoxTracker ----

struct OpenCvBoxTracker::Box {
  AnchorSpec spec;
  cv::Ptr<cv::Tracker> tracker;
  cv::Rect initial;
  cv::Rect current;
  AnchorState state;
  bool ever_lost = false;
  int64_t first_us = kNever, last_good_us = kNever;
};

OpenCvBoxTracker::OpenCvBoxTracker(BoxTrackerKind kind) : kind_(kind) {}
OpenCvBoxTracker::~OpenCvBoxTracker() = default;

void OpenCvBoxTracker::addAnchor(const AnchorSpec& spec, const cv::Mat& reference) {
  for (const auto& b : boxes_)
    if (b->spec.id == spec.id) throw UsageError("duplicate anchor id '" + spec.id + "'");
  const cv::Mat bgr = bgrImage(reference);
  const cv::Rect2d bb = boundingBox(spec.region.outline);
  const cv::Rect box = cv::Rect(cvRound(bb.x + 0.5), cvRound(bb.y + 0.5), cvRound(bb.width),
                                cvRound(bb.height)) &
                       cv::Rect(0, 0, bgr.cols, bgr.rows);
  if (box.width < 4 || box.height < 4)
    throw Error("anchor '" + spec.id + "': its box lies outside the reference image");
  auto b = std::make_unique<Box>();
  b->spec = spec;
  if (kind_ == BoxTrackerKind::kCsrt)
    b->tracker = cv::TrackerCSRT::create();
  else
    b->tracker = cv::TrackerKCF::create();
  b->tracker->init(bgr, box);
  b->initial = b->current = box;
  b->state.id = spec.id;
  boxes_.push_back(std::move(b));
}

void OpenCvBoxTracker::removeAnchor(const std::string& id) {
  std::erase_if(boxes_, [&](const auto& b) { return b->spec.id == id; });
}

std::vector<AnchorState> OpenCvBoxTracker::update(const Frame& frame, const cv::Mat&) {
  const cv::Mat bgr = bgrImage(frame);
  std::vector<AnchorState> states;
  for (auto& b : boxes_) {
    if (b->first_us == kNever) b->first_us = frame.pts_us;
    AnchorState& s = b->state;
    cv::Rect box;
    const bool ok = b->tracker->update(bgr, box);
    if (ok) {
      b->current = box;
      const cv::Point2d c0(b->initial.x + b->initial.width / 2.0,
                           b->initial.y + b->initial.height / 2.0);
      const cv::Point2d c1(box.x + box.width / 2.0, box.y + box.height / 2.0);
      const double scale = std::sqrt(static_cast<double>(box.area()) / b->initial.area());
      s.reference_to_frame = scaleAbout(c0, scale, c1.x - c0.x, c1.y - c0.y);
      s.status = b->ever_lost && s.status == AnchorStatus::kLost ? AnchorStatus::kReacquired
                                                                 : AnchorStatus::kTracking;
      s.confidence = 1.0;
      s.inliers = 1;
      b->last_good_us = frame.pts_us;
    } else {
      b->ever_lost = true;
      s.status = AnchorStatus::kLost;
      s.confidence = 0.0;
      s.inliers = 0;
    }
    s.time_since_good_s =
        ok ? 0.0 : secondsSince(frame.pts_us, b->last_good_us == kNever ? b->first_us
                                                                         : b->last_good_us);
    states.push_back(s);
  }
  return states;
}

std::vector<AnchorDebug> OpenCvBoxTracker::debug() const {
  std::vector<AnchorDebug> out;
  for (const auto& b : boxes_) {
    AnchorDebug d;
    d.id = b->spec.id;
    if (hasPose(b->state.status)) d.region = mappedOutline(b->state.reference_to_frame, b->spec);
    out.push_back(std::move(d));
  }
  return out;
}

}  // namespace lapar
