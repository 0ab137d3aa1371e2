#include "tracking/anchor/lk_anchor_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/video/tracking.hpp>

#include "media/error.h"
#include "media/geometry.h"
#include "tracking/anchor/anchor_geometry.h"

namespace lapar {
namespace {

int minInliers(MotionModel model) { return std::max(8, 2 * minimalSampleSize(model) + 2); }

bool glare(const cv::Mat& grey, const cv::Point2f& p, int level) {
  const cv::Point ip(cvRound(p.x), cvRound(p.y));
  return cv::Rect(0, 0, grey.cols, grey.rows).contains(ip) && grey.at<uchar>(ip) >= level;
}


}  // namespace

struct LkAnchorTracker::Track {
  std::unique_ptr<AnchorTemplate> templ;
  AnchorStatus status = AnchorStatus::kAcquiring;
  bool ever_found = false;
  bool good_last_frame = false;        // points / h are from the previous frame
  bool followed = false;               // tracked from the previous frame into this one
  bool verified = false;               // this frame's pose was verified (not carried)
  bool verified_before = false;        // ... and the previous frame's
  bool looks_right = false;            // this frame: the reference matches at the predicted pose
  std::optional<cv::Matx33d> predicted;  // while lost: where the camera's motion puts it
  bool predicted_by_background = false;  // every step of `predicted` was a background motion
  cv::Matx33d h = cv::Matx33d::eye();  // last good model
  cv::Matx33d h_before = cv::Matx33d::eye();  // the good model one frame before h
  std::vector<cv::Point2f> points;     // per corner, where the previous frame showed it
  std::vector<uchar> alive;
  int inliers = 0;
  int lost_frames = 0;                 // since the last good frame
  int unverified_in_view = 0;          // of those, frames with its point in the picture
  double confidence = 0.0;
  int64_t first_seen_us = kNever;
  int64_t last_good_us = kNever;
  AnchorDebug debug;
};

LkAnchorTracker::LkAnchorTracker(const LaparTrackerParams& params)
    : params_(params), background_(params.background) {}
LkAnchorTracker::~LkAnchorTracker() = default;

void LkAnchorTracker::addAnchor(const AnchorSpec& spec, const cv::Mat& reference) {
  for (const auto& t : tracks_)
    if (t->templ->spec().id == spec.id) throw UsageError("duplicate anchor id '" + spec.id + "'");
  auto track = std::make_unique<Track>();
  track->templ = std::make_unique<AnchorTemplate>(spec, greyImage(reference), params_.templ);
  track->debug.id = spec.id;
  tracks_.push_back(std::move(track));
}

void LkAnchorTracker::removeAnchor(const std::string& id) {
  std::erase_if(tracks_, [&](const auto& t) { return t->templ->spec().id == id; });
}

std::vector<AnchorState> LkAnchorTracker::update(const Frame& frame,
                                                 const cv::Mat& instrument_mask) {
  std::swap(previous_, current_);  // keeps both buffers alive for reuse
  current_.build(frame, params_.pyramid);
  const bool continuous = have_previous_ && previous_.size() == current_.size();
  have_previous_ = true;
  keypoints_.reset();
  motion_.reset();
  // Nothing to predict without anchors (a session before any is added).
  if (continuous && params_.background_prediction && !tracks_.empty())
    motion_ = background_.estimate(previous_, current_);
  else
    background_ = BackgroundMotion(params_.background);  // no stale motion as the next guess

  // Tracked anchors first: their motion carries the lost ones' predicted place along.
  std::vector<Track*> searching;
  std::vector<Track*> lost_before;  // lost on an earlier frame: their prediction is a frame old
  for (auto& t : tracks_) {
    Track& track = *t;
    if (track.first_seen_us == kNever) track.first_seen_us = frame.pts_us;
    track.debug = AnchorDebug{track.templ->spec().id, {}, {}, {}};
    track.followed = false;
    track.verified_before = continuous && track.verified;
    track.verified = false;
    track.looks_right = false;
    if (!continuous) track.good_last_frame = false;
    if (!track.good_last_frame) lost_before.push_back(&track);
    if (!track.good_last_frame || !follow(track, instrument_mask)) searching.push_back(&track);
  }
  const std::optional<cv::Matx33d> motion = continuous ? cameraMotion() : std::nullopt;
  for (Track* track : lost_before) {
    if (!track->predicted) continue;
    track->predicted = motion ? std::optional(*motion * *track->predicted) : std::nullopt;
    track->predicted_by_background &= motion_.has_value();
  }
  for (Track* track : searching) {
    if (acquire(*track, instrument_mask)) continue;
    if (mayCarry(*track))
      carry(*track);
    else
      recordFailure(*track);
  }
  std::vector<AnchorState> states;
  for (const auto& t : tracks_) states.push_back(stateOf(*t));
  return states;
}

// The anchors verified on this frame and the one before are the witnesses: the background
// motion must move at least half of them as they moved.
bool LkAnchorTracker::backgroundAgrees() const {
  if (!motion_) return false;
  int witnesses = 0, agreeing = 0;
  for (const auto& t : tracks_) {
    if (!t->followed || !t->verified_before) continue;
    ++witnesses;
    const cv::Point2d p = t->templ->spec().region.point;
    agreeing += cv::norm(applyHomography(motion_->h * t->h_before, p) -
                         applyHomography(t->h, p)) <= params_.carry_agreement_px;
  }
  return 2 * agreeing >= witnesses;
}

std::optional<cv::Matx33d> LkAnchorTracker::cameraMotion() const {
  if (motion_) return motion_->h;
  // The frame-to-frame motion of the best anchor followed this frame (planar scenes: the same
  // for every anchor on the plate).
  const Track* best = nullptr;
  for (const auto& t : tracks_)
    if (t->followed && (!best || t->inliers > best->inliers)) best = t.get();
  if (!best) return std::nullopt;
  return cv::Matx33d(best->h * best->h_before.inv());
}

std::optional<cv::Matx33d> LkAnchorTracker::flowGuess(Track& track, const cv::Mat& mask) {
  const MotionModel model = track.templ->spec().model;
  std::vector<cv::Point2f> from, to;
  std::vector<int> index;
  const cv::Matx33d motion = predictedPose(track) * track.h.inv();
  for (size_t j = 0; j < track.points.size(); ++j) {
    if (!track.alive[j]) continue;
    from.push_back(track.points[j]);
    to.emplace_back(applyHomography(motion, cv::Point2d(track.points[j])));
    index.push_back(static_cast<int>(j));
  }
  if (static_cast<int>(from.size()) < minInliers(model)) return std::nullopt;
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.03);
  std::vector<uchar> st_fwd, st_bwd;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(previous_.levels(), current_.levels(), from, to, st_fwd, err,
                           params_.flow_window, params_.pyramid.max_level, criteria,
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  std::vector<cv::Point2f> back = from;
  cv::calcOpticalFlowPyrLK(current_.levels(), previous_.levels(), to, back, st_bwd, err,
                           params_.flow_window, params_.pyramid.max_level, criteria,
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  std::vector<cv::Point2f> src, dst;
  for (size_t k = 0; k < from.size(); ++k) {
    if (!st_fwd[k] || !st_bwd[k] || !std::isfinite(to[k].x) || !std::isfinite(to[k].y) ||
        !(cv::norm(back[k] - from[k]) <= params_.max_fb_px))
      continue;
    if (onMask(mask, to[k])) continue;
    const int level = track.templ->params().glare_level;
    if (glare(previous_.grey(), from[k], level) || glare(current_.grey(), to[k], level)) continue;
    src.push_back(track.templ->corners()[index[k]]);
    dst.push_back(to[k]);
  }
  const ModelFit fit = fitModel(model, src, dst, params_.flow_threshold_px);
  if (!fit.ok || fit.inlier_count < minInliers(model)) return std::nullopt;
  if (checkGeometry(fit.h, track.templ->quad()) != GeometryFault::kNone) return std::nullopt;
  if (areaChange(track.h, fit.h, track.templ->quad()) > params_.max_area_change)
    return std::nullopt;
  return fit.h;
}

bool LkAnchorTracker::follow(Track& track, const cv::Mat& mask) {
  const cv::Matx33d predicted = predictedPose(track);
  Registration reg;
  // The background's motion usually puts the anchor within a pixel or two: registered from
  // there on level 0, the anchor's own flow is not needed.
  const bool from_background = motion_ && params_.register_from_background;
  if (from_background) {
    reg = track.templ->registerTo(current_, predicted, mask, 0);
    track.looks_right = reg.clear_fraction >= params_.acquire_min_clear;
  }
  if (!from_background || !acceptable(track, reg, false)) {
    const std::optional<cv::Matx33d> flow = flowGuess(track, mask);
    // A flow model is good to a pixel: refine it on level 0 (robust to partial occlusion), and
    // on the coarse levels too only if that fails or there is no flow model. Without a flow
    // model the prediction is still worth registering from (a blurred frame).
    if (flow) reg = track.templ->registerTo(current_, *flow, mask, 0);
    if (!flow || !acceptable(track, reg, false))
      reg = track.templ->registerTo(current_, flow ? *flow : predicted, mask);
  }
  if (acceptable(track, reg, false)) {
    adopt(track, reg, true);
    track.status = AnchorStatus::kTracking;
    track.followed = true;
    return true;
  }
  // Lost this frame: searched for at once, from where it should have been.
  track.predicted = predicted;
  track.predicted_by_background = motion_.has_value();
  return false;
}

// Where the anchor should be this frame: moved as the background moved, or else at its own
// constant velocity.
cv::Matx33d LkAnchorTracker::predictedPose(const Track& track) const {
  if (motion_) return motion_->h * track.h;
  return params_.predict ? cv::Matx33d(track.h * track.h_before.inv() * track.h) : track.h;
}

bool LkAnchorTracker::mayCarry(const Track& track) const {
  if (params_.carry_max_frames <= 0 || !track.ever_found || !track.predicted ||
      !track.predicted_by_background)
    return false;
  if (track.unverified_in_view >= params_.carry_max_frames || !backgroundAgrees()) return false;
  // Only where someone could see it: out of the picture it is searched for, not reported.
  return pointInView(*track.predicted, track, params_.carry_border_px);
}

bool LkAnchorTracker::pointInView(const cv::Matx33d& h, const Track& track,
                                  double margin_px) const {
  const cv::Point2d p = applyHomography(h, track.templ->spec().region.point);
  return p.x >= -margin_px && p.y >= -margin_px &&
         p.x <= current_.size().width - 1 + margin_px &&
         p.y <= current_.size().height - 1 + margin_px;
}

void LkAnchorTracker::carry(Track& track) {
  const cv::Matx33d step = *track.predicted * track.h.inv();
  track.h_before = track.good_last_frame ? track.h : *track.predicted;
  for (auto& p : track.points) p = cv::Point2f(applyHomography(step, cv::Point2d(p)));
  if (!track.good_last_frame) track.alive.assign(track.alive.size(), 0);  // stale points
  track.h = *track.predicted;
  track.predicted.reset();
  track.good_last_frame = true;
  track.followed = false;
  track.status = AnchorStatus::kTracking;
  ++track.lost_frames;  // frames since it was last verified
  if (!(params_.carry_by_appearance && track.looks_right)) ++track.unverified_in_view;
  track.inliers = 0;
  track.confidence = 0.5 * (1.0 - double(track.unverified_in_view) / params_.carry_max_frames);
  for (const auto& p : mapPoints(track.h, track.templ->spec().region.outline))
    track.debug.region.emplace_back(p);
}

bool LkAnchorTracker::acquire(Track& track, const cv::Mat& mask) {
  const AnchorTemplate& templ = *track.templ;
  struct Guess {
    cv::Matx33d h;
    bool local;  // where the anchor just was: the tracking criterion is enough there
  };
  std::vector<Guess> guesses;
  // Where the camera's motion has carried it, where it was (an instrument passed over it), or
  // in place on a same-size reference; then anywhere, by its descriptors.
  const bool recent = track.lost_frames < params_.local_search_frames;
  bool may_be_in_view = true;
  if (track.predicted) {
    // A prediction carried by the background all along is as good as a recent position.
    guesses.push_back({*track.predicted, recent || track.predicted_by_background});
    may_be_in_view = fractionInside(mapPoints(*track.predicted, templ.support()),
                                    current_.size()) >= params_.min_visible_fraction;
  }
  if (track.ever_found)
    guesses.push_back({track.h, recent && !track.predicted});
  else if (templ.referenceSize() == current_.size())
    guesses.push_back({cv::Matx33d::eye(), false});
  for (int attempt = 0; attempt < 2; ++attempt) {
    // While the camera's motion says the region is out of view, ORB need not look for it.
    if (attempt == 1 && may_be_in_view)
      if (auto candidate = matchAnchor(templ, frameKeypoints(!track.ever_found)))
        guesses.push_back({*candidate, false});
    for (const auto& guess : guesses) {
      const Registration first = templ.registerTo(current_, guess.h, mask);
      if (!first.ok) continue;
      // A second registration from the refined model measures the appearance match exactly.
      const Registration reg = templ.registerTo(current_, first.h, mask);
      const bool near_guess = cornerShift(guess.h, reg.h, templ.quad()) <=
                              params_.local_search_px;
      if (!acceptable(track, reg, !(guess.local && near_guess))) continue;
      const bool was_found = track.ever_found;
      adopt(track, reg, false);
      track.status = was_found ? AnchorStatus::kReacquired : AnchorStatus::kTracking;
      return true;
    }
    guesses.clear();
  }
  return false;
}

bool LkAnchorTracker::acceptable(const Track& track, const Registration& reg,
                                 bool acquiring) const {
  if (!reg.ok || reg.inliers < minInliers(track.templ->spec().model)) return false;
  if (reg.visible < params_.min_visible_fraction * reg.corners) return false;
  // Most corners agree, or fewer do but much of the region still looks exactly like the
  // reference (an instrument over the rest).
  if (reg.inliers < params_.min_inlier_fraction * reg.visible &&
      reg.clear_fraction < params_.acquire_min_clear)
    return false;
  if (checkGeometry(reg.h, track.templ->quad()) != GeometryFault::kNone) return false;
  if (acquiring) return reg.clear_fraction >= params_.acquire_min_clear;
  return track.lost_frames > 0 ||
         areaChange(track.h, reg.h, track.templ->quad()) <= params_.max_area_change;
}

void LkAnchorTracker::adopt(Track& track, const Registration& reg, bool continuing) {
  track.h_before = continuing ? track.h : reg.h;
  track.h = reg.h;
  track.points = reg.frame_points;
  track.alive = reg.inlier;
  track.inliers = reg.inliers;
  track.confidence = std::clamp(reg.inliers / (0.6 * reg.corners), 0.0, 1.0);
  track.good_last_frame = true;
  track.verified = true;
  track.ever_found = true;
  track.predicted.reset();
  track.lost_frames = 0;
  track.unverified_in_view = 0;
  track.last_good_us = current_.ptsUs();
  for (const auto& p : mapPoints(track.h, track.templ->spec().region.outline))
    track.debug.region.emplace_back(p);
  for (size_t j = 0; j < reg.frame_points.size(); ++j) {
    if (!reg.measured[j]) continue;
    track.debug.features.push_back(reg.frame_points[j]);
    track.debug.inlier.push_back(reg.inlier[j]);
  }
}

void LkAnchorTracker::recordFailure(Track& track) {
  track.good_last_frame = false;
  track.followed = false;
  track.status = track.ever_found ? AnchorStatus::kLost : AnchorStatus::kAcquiring;
  ++track.lost_frames;
  if (pointInView(track.predicted ? *track.predicted : track.h, track, 0))
    ++track.unverified_in_view;
  track.inliers = 0;
  track.confidence = 0.0;
}

AnchorState LkAnchorTracker::stateOf(const Track& track) const {
  AnchorState s;
  s.id = track.templ->spec().id;
  s.status = track.status;
  s.reference_to_frame = track.h;
  s.confidence = track.confidence;
  s.inliers = track.inliers;
  const int64_t since = track.last_good_us == kNever ? track.first_seen_us : track.last_good_us;
  s.time_since_good_s = hasPose(track.status) ? 0.0 : (current_.ptsUs() - since) / 1e6;
  return s;
}

std::vector<AnchorDebug> LkAnchorTracker::debug() const {
  std::vector<AnchorDebug> out;
  for (const auto& t : tracks_) out.push_back(t->debug);
  return out;
}

const FrameKeypoints& LkAnchorTracker::frameKeypoints(bool thorough) {
  // A first acquisition (another day's video) is worth more keypoints than a re-acquisition;
  // the frame's keypoints are computed once, as many as the first anchor to ask needs.
  if (!keypoints_)
    keypoints_ = detectFrameKeypoints(
        current_, thorough ? params_.first_acquire_features : params_.acquire_features,
        params_.acquire_max_side_px);
  return *keypoints_;
}

}  // namespace lapar
