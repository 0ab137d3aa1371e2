#include "tracking/tools/tool_tracker.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <opencv2/video/tracking.hpp>
#include <utility>

#include "media/error.h"
#include "tracking/tools/tool_geometry.h"

namespace lapar {
namespace {

enum class TrackStatus { kLost, kTentative, kVisible, kOccluded };

constexpr int kMinFlowPoints = 4;
constexpr double kFlowBackErrorPx = 1.0;
constexpr double kAlongAxisFlowScale = 25.0;
constexpr int kJustLostFrames = 3;
// A track's axis last seen longer ago than this no longer tells one blade from closed jaws
// that have turned with the instrument since.
constexpr double kStaleAxisS = 0.25;
constexpr double kTimeSlackS = 1e-3;  // frame times summed in floating point
constexpr double kMergeMinPx = 30;  // tips nearer than this merge, whatever their widths
constexpr double kAxisAngleRad = 25 * 3.14159265358979323846 / 180;
// A blade this far off its track's axis belongs to open jaws: the shaft detector's narrowest
// opening told from closed (its partner search's).
constexpr double kOneBladeOffAxisRad = 6 * 3.14159265358979323846 / 180;

double angleBetween(const cv::Vec2d& a, const cv::Vec2d& b) {
  const double na = cv::norm(a), nb = cv::norm(b);
  if (na < 1e-9 || nb < 1e-9) return 0;
  return std::acos(std::clamp(a.dot(b) / (na * nb), -1.0, 1.0));
}

// Unknown directions (a detector without an axis) count as the same.
bool pointsTheSameWay(const cv::Vec2d& a, const cv::Vec2d& b) {
  return angleBetween(a, b) <= kAxisAngleRad;
}

// Two tips closer than two shaft widths (kMergeMinPx at least): their shafts merge in a
// detector's mask, and one detection there cannot be told from the other.
bool withinTwoWidths(const cv::Point2d& a, const cv::Point2d& b, double width_a, double width_b) {
  return cv::norm(a - b) < std::max(kMergeMinPx, 2.0 * std::max(width_a, width_b));
}

// Whether a displacement runs along a shaft direction (either way, within kAxisAngleRad).
bool onShaftAxis(const cv::Vec2d& shaft_dir, const cv::Point2d& d) {
  const double n = cv::norm(shaft_dir) * cv::norm(d);
  return n > 0 && std::abs(shaft_dir[0] * d.x + shaft_dir[1] * d.y) >= n * std::cos(kAxisAngleRad);
}

// The speed along an axis (0 with none).
double axialSpeed(const cv::Vec2d& axis, const cv::Point2d& velocity) {
  const double n = cv::norm(axis);
  return n > 0 ? std::abs(velocity.x * axis[0] + velocity.y * axis[1]) / n : 0.0;
}

}  // namespace

struct ToolTracker::Track {
  std::string id;
  TrackStatus status = TrackStatus::kLost;
  TipKalman kalman;
  int hits = 0, misses = 0;
  cv::Vec2d shaft_dir;
  double width_px = 0;
  double confidence = 0;
  double seen_score = 0;  // the score of its last detection
  cv::Point2d seen_tip;   // where it was last detected
  cv::Point2d seen_velocity;  // px/s between its last two detections
  double unseen_s = 0;    // time since then
  int candidate = -1;     // assigned this frame
  cv::Point2d last_tip;   // posterior after the previous frame (optical flow starts here)
  // This frame's candidate was one blade of its jaws (oneBladeOffAxis): the tip is taken as
  // held_tip (tipFor; in the first such frame, where it was predicted), and blade_offset and
  // blade_dir keep where that lay from the blade's end and which way the blade pointed then.
  bool held = false, held_before = false;
  cv::Point2d held_tip, blade_offset;
  cv::Vec2d blade_dir;
  double jaw_length_px = 0;      // from its last detection that saw where the jaws pivot
  bool axis_from_blade = false;  // its axis is a lone blade's (all it was started from)
  // Carried, the flow saw it slide along its axis (lostSlidingAlongItsAxis).
  bool flow_slid = false;
  bool held_outside = false;  // held_tip lies outside the picture (outsidePicture)
  bool active() const { return status != TrackStatus::kLost; }
  void lose() {
    status = TrackStatus::kLost;
    hits = 0;
  }
};

ToolTracker::ToolTracker(std::unique_ptr<ToolDetector> detector, ToolTrackerParams params)
    : detector_(std::move(detector)), params_(std::move(params)) {
  if (!detector_) throw Error("tool tracker: no detector");
  // A detector that names its instruments (markers, trained parts) names the tracks too.
  if (!detector_->tools().empty()) params_.tools = detector_->tools();
  if (params_.tools.empty()) throw Error("tool tracker: no tools to track");
  for (const std::string& id : params_.tools) {
    Track t;
    t.id = id;
    tracks_.push_back(t);
  }
}

ToolTracker::~ToolTracker() = default;

std::vector<ToolState> ToolTracker::update(const Frame& frame) {
  if (frame.image.empty() || frame.image.type() != CV_8UC3)
    throw Error("tool tracking: frame " + std::to_string(frame.index) +
                " has no BGR image (open the source with want_image and BGR pixels)");
  return update(frame.image, frame.pts_us);
}

std::vector<ToolState> ToolTracker::update(const cv::Mat& bgr, int64_t pts_us) {
  CV_Assert(bgr.type() == CV_8UC3);
  if (px_per_mm_ <= 0)
    px_per_mm_ = params_.px_per_mm > 0 ? params_.px_per_mm : bgr.cols / params_.view_width_mm;
  const double dt_s = last_pts_us_ < 0 ? 0.0 : (pts_us - last_pts_us_) / 1e6;
  last_pts_us_ = pts_us;
  predictAll(dt_s);
  picture_.reset();
  candidates_.clear();
  for (ToolCandidate& c : detector_->detect(bgr))
    if (c.score >= params_.min_score) candidates_.push_back(std::move(c));
  associate(bgr.size());
  researchGates(bgr);
  for (Track& t : tracks_) t.held_outside = t.held && outsidePicture(bgr, t.held_tip);
  const cv::Mat grey = params_.optical_flow ? flowGrey(bgr) : cv::Mat();
  carryUnseen(bgr, grey, dt_s);
  startTracks(bgr.size());
  for (Track& t : tracks_)
    if (t.active()) t.last_tip = t.kalman.position();
  grey.copyTo(previous_grey_);
  ++frame_count_;
  return states();
}

// The frame in grey for optical flow, halved until at most flow_width_px wide: the flow's
// cost grows with the frame's area, and a carried tip needs no finer motion than that.
cv::Mat ToolTracker::flowGrey(const cv::Mat& bgr) {
  const cv::Mat grey = greyImage(bgr);
  flow_scale_ = 1;
  while (params_.flow_width_px > 0 && grey.cols * flow_scale_ > params_.flow_width_px &&
         grey.rows * flow_scale_ >= 2)
    flow_scale_ *= 0.5;
  if (flow_scale_ == 1) return grey;
  cv::Mat small;
  areaDownscale(grey, small, flow_scale_);
  return small;
}

void ToolTracker::predictAll(double dt_s) {
  for (Track& t : tracks_) {
    t.candidate = -1;
    t.held_before = t.held;
    t.held = false;
    t.unseen_s += dt_s;
    if (t.active()) t.kalman.predict(dt_s);
  }
}

// Joint assignment of candidates to active tracks that minimises the summed cost; a track left
// without a candidate costs the gate, so any gated match is preferred to none.
void ToolTracker::associate(cv::Size) {
  assigned_.assign(candidates_.size(), -1);
  std::vector<int> active;
  for (size_t i = 0; i < tracks_.size(); ++i)
    if (tracks_[i].active()) active.push_back(static_cast<int>(i));
  const double none = params_.gate_chi2;
  std::vector<std::vector<double>> cost(active.size(),
                                        std::vector<double>(candidates_.size(), -1));
  for (size_t a = 0; a < active.size(); ++a) {
    const Track& t = tracks_[active[a]];
    // While two tips cross, only a candidate within the measurement noise of the prediction is
    // the tip; the rest of the gate holds the merged shafts' ends.
    const bool crossing_now = crossing(t);
    const double r = t.kalman.measurementNoisePx2();
    for (size_t c = 0; c < candidates_.size(); ++c) {
      const ToolCandidate& cand = candidates_[c];
      if (!cand.label.empty() && cand.label != t.id) continue;
      const cv::Point2d tip = tipFor(t, cand);
      const double d2 = t.kalman.mahalanobis2(tip);
      if (d2 > params_.gate_chi2) continue;
      const cv::Point2d off = tip - t.kalman.position();
      if (crossing_now && off.dot(off) > params_.gate_chi2 * r) continue;
      const double angle = angleBetween(t.shaft_dir, cand.shaft_dir);
      cost[a][c] = d2 + params_.direction_weight * angle * angle;
    }
  }
  std::vector<int> choice(active.size(), -1), best;
  std::vector<char> taken(candidates_.size(), 0);
  double best_cost = std::numeric_limits<double>::max();
  std::function<void(size_t, double)> search = [&](size_t a, double sum) {
    if (sum >= best_cost) return;
    if (a == active.size()) {
      best_cost = sum;
      best = choice;
      return;
    }
    for (size_t c = 0; c < candidates_.size(); ++c) {
      if (taken[c] || cost[a][c] < 0) continue;
      taken[c] = 1;
      choice[a] = static_cast<int>(c);
      search(a + 1, sum + cost[a][c]);
      taken[c] = 0;
    }
    choice[a] = -1;
    search(a + 1, sum + none);
  };
  search(0, 0.0);
  for (size_t a = 0; a < active.size(); ++a)
    if (!best.empty() && best[a] >= 0) assign(active[a], best[a], false);
}

void ToolTracker::assign(int track, int candidate, bool second_look) {
  Track& t = tracks_[track];
  const ToolCandidate& c = candidates_[candidate];
  assigned_[candidate] = track;
  t.candidate = candidate;
  t.flow_slid = false;
  // One blade of open jaws: the tip keeps the offset from the blade's end that it had when the
  // blade was first seen alone (the instrument moves as one piece; its tip is not seen),
  // turned as the blade turns (tipFor).
  t.held = oneBladeOffAxis(t, c);
  if (t.held) t.held_tip = t.held_before ? tipFor(t, c) : t.kalman.position();
  if (t.held && !t.held_before) {
    t.blade_offset = t.held_tip - c.tip_px;
    t.blade_dir = c.shaft_dir / cv::norm(c.shaft_dir);
  }
  t.kalman.update(t.held ? t.held_tip : c.tip_px);
  ++t.hits;
  t.misses = 0;
  // A blade's own direction is not the instrument's axis: jaws opening a little at a time
  // would turn the axis with them, and never look off it. Only a track that has no other
  // axis takes it.
  if (cv::norm(c.shaft_dir) > 0 && (!c.one_blade || t.axis_from_blade)) {
    t.shaft_dir = c.shaft_dir;
    t.axis_from_blade = c.one_blade;
  }
  if (c.width_px > 0) t.width_px = c.width_px;
  if (c.jaw_length_px > 0) t.jaw_length_px = c.jaw_length_px;
  t.confidence = c.score;
  // A second look's weak score does not lower the bar for a takeover (see staleFor).
  if (!second_look) t.seen_score = c.score;
  const cv::Point2d seen = t.held ? t.held_tip : c.tip_px;
  if (t.hits > 1 && t.unseen_s > 0) t.seen_velocity = (seen - t.seen_tip) * (1.0 / t.unseen_s);
  t.seen_tip = seen;
  t.unseen_s = 0;
  if (t.status == TrackStatus::kOccluded ||
      (t.status == TrackStatus::kTentative && t.hits >= params_.confirm_frames))
    t.status = TrackStatus::kVisible;
}

// A shown track that got no candidate asks the detector to look again inside its gate at the
// detector's lower bar: a still or half-hidden instrument often scores just under the bar that
// a new track needs, and the prediction makes a weaker hit at the right place credible.
void ToolTracker::researchGates(const cv::Mat& bgr) {
  for (size_t i = 0; i < tracks_.size(); ++i) {
    Track& t = tracks_[i];
    if (t.candidate >= 0 || (t.status != TrackStatus::kVisible && t.status != TrackStatus::kOccluded))
      continue;
    const cv::Matx22d s = t.kalman.innovationCovariance();
    const double reach = std::sqrt(params_.gate_chi2 * std::max(s(0, 0), s(1, 1)));
    const cv::Point2d p = t.kalman.position();
    const cv::Rect region(cvFloor(p.x - reach), cvFloor(p.y - reach), cvCeil(2 * reach) + 1,
                          cvCeil(2 * reach) + 1);
    if ((region & cv::Rect(0, 0, bgr.cols, bgr.rows)).area() == 0) continue;
    for (ToolCandidate& c : detector_->redetect(bgr, region, t.id)) {  // best first
      if (c.score < params_.min_gated_score || (!c.label.empty() && c.label != t.id) ||
          t.kalman.mahalanobis2(c.tip_px) > params_.gate_chi2)
        continue;
      candidates_.push_back(std::move(c));
      assigned_.push_back(-1);
      assign(static_cast<int>(i), static_cast<int>(candidates_.size()) - 1, true);
      break;
    }
  }
}

// Undetected tips: optical flow on the instrument just behind the tip carries them for a
// while; a track whose prediction leaves the picture (the frame, or the inside of its
// letterbox bars, where nothing can be seen and the flow has nothing to follow), or that
// stays unseen too long, is lost.
void ToolTracker::carryUnseen(const cv::Mat& bgr, const cv::Mat& grey, double dt_s) {
  bool pyramids_built = false;
  for (Track& t : tracks_) {
    if (!t.active() || t.candidate >= 0) continue;
    ++t.misses;
    if (t.status == TrackStatus::kTentative || t.unseen_s > params_.max_occluded_s + kTimeSlackS ||
        outsidePicture(bgr, t.kalman.position())) {
      t.lose();
      continue;
    }
    t.status = TrackStatus::kOccluded;
    t.confidence *= 0.8;
    if (!params_.optical_flow || previous_grey_.size() != grey.size()) continue;
    if (!pyramids_built) {
      const PyramidParams pp{cv::Size(21, 21), 3};
      // The last frame's pyramid, when a track was carried then, is this frame's previous one.
      if (!pyramid_.empty() && pyramid_.index() == frame_count_ - 1)
        std::swap(previous_pyramid_, pyramid_);
      else
        previous_pyramid_.build(previous_grey_, 0, frame_count_ - 1, pp);
      pyramid_.build(grey, 0, frame_count_, pp);
      pyramids_built = true;
    }
    const auto motion = flowMotion(t);
    if (!motion) continue;
    t.kalman.update(t.last_tip + *motion, flowNoise(t));
    // Where the flow does see the instrument slide (rings, the jaws), it is being withdrawn:
    // the prediction lags it from here on, and the flow soon loses it.
    if (params_.max_carried_axial_speed_mm_s > 0 && dt_s > 0 &&
        axialSpeed(t.shaft_dir, *motion * (1 / dt_s)) >
            params_.max_carried_axial_speed_mm_s * px_per_mm_)
      t.flow_slid = true;
  }
}

// Flow on a uniform shaft sees its motion across the axis only (the aperture problem): along
// the axis its measurement is trusted kAlongAxisFlowScale times less than R, so the prediction
// carries a tool that slides along its own axis (withdrawn through a trocar).
cv::Matx22d ToolTracker::flowNoise(const Track& t) const {
  const double r = t.kalman.measurementNoisePx2();
  const double across = params_.flow_r_scale * r;
  if (cv::norm(t.shaft_dir) <= 0) return {across, 0, 0, across};
  const cv::Vec2d a = t.shaft_dir / cv::norm(t.shaft_dir);
  const double along = kAlongAxisFlowScale * r;
  // R = along a a^T + across n n^T, n perpendicular to a.
  return {along * a[0] * a[0] + across * a[1] * a[1], (along - across) * a[0] * a[1],
          (along - across) * a[0] * a[1], along * a[1] * a[1] + across * a[0] * a[0]};
}

// The tip's motion since the previous frame from pyramidal LK on the instrument: points along
// the shaft behind the last tip, far enough back that whatever covers the jaws covers only a
// minority of them (a grid when the axis is unknown).
std::optional<cv::Point2d> ToolTracker::flowMotion(const Track& t) {
  const double s = flow_scale_;  // frame pixels to the flow's
  const double w = t.width_px > 0 ? t.width_px : 12.0;
  const bool axis = cv::norm(t.shaft_dir) > 0;
  const cv::Point2d along = axis ? cv::Point2d(t.shaft_dir[0], t.shaft_dir[1]) : cv::Point2d(1, 0);
  const cv::Point2d across(-along.y, along.x);
  std::vector<cv::Point2f> from;
  for (double k = axis ? 0.5 : -1.0; k <= (axis ? 8.0 : 1.0); k += 0.5)
    for (double side : {-0.25, 0.0, 0.25}) {
      const cv::Point2d p = t.last_tip + along * (k * w) + across * (side * w * (axis ? 1 : 4));
      if (distanceToBorder(p * s, pyramid_.size()) > 2) from.emplace_back(p * s);
    }
  if (from.size() < kMinFlowPoints) return std::nullopt;
  std::vector<cv::Point2f> to, back;
  std::vector<uchar> ok, ok_back;
  std::vector<float> err;
  const cv::TermCriteria term(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.03);
  cv::calcOpticalFlowPyrLK(previous_pyramid_.levels(), pyramid_.levels(), from, to, ok, err,
                           cv::Size(21, 21), previous_pyramid_.levelCount() - 1, term);
  cv::calcOpticalFlowPyrLK(pyramid_.levels(), previous_pyramid_.levels(), to, back, ok_back,
                           err, cv::Size(21, 21), previous_pyramid_.levelCount() - 1, term);
  std::vector<double> dx, dy;
  for (size_t i = 0; i < from.size(); ++i)
    if (ok[i] && ok_back[i] && cv::norm(back[i] - from[i]) < kFlowBackErrorPx) {
      dx.push_back(to[i].x - from[i].x);
      dy.push_back(to[i].y - from[i].y);
    }
  if (dx.size() < kMinFlowPoints) return std::nullopt;
  return cv::Point2d(median(dx), median(dy)) * (1 / s);
}

// Whether a point lies outside the picture (the frame, or the inside of its letterbox bars) by
// more than out_of_view_margin_px. The picture is found once a frame, when first asked.
bool ToolTracker::outsidePicture(const cv::Mat& bgr, const cv::Point2d& p) {
  if (!picture_) picture_ = pictureInside(bgr);
  return distanceToBorder(p - cv::Point2d(picture_->tl()), picture_->size()) <
         -params_.out_of_view_margin_px;
}

// Whether a detection could take over a track that got none this frame: the track is being
// carried, not crossing another, and the detection is from its side and at least min_score.
bool ToolTracker::couldTakeOver(const Track& t, const ToolCandidate& c, double min_score) const {
  return t.status == TrackStatus::kOccluded && t.candidate < 0 && c.score >= min_score &&
         (c.label.empty() || c.label == t.id) && !crossing(t);
}

// Another shown tip within two shaft widths, unless the detector still sees the two apart:
// what it finds where their shafts merge (the merged blob's ends) is neither tip.
bool ToolTracker::crossing(const Track& t) const {
  return std::any_of(tracks_.begin(), tracks_.end(), [&](const Track& o) {
    return &o != &t && o.active() && o.status != TrackStatus::kTentative &&
           withinTwoWidths(o.kalman.position(), t.kalman.position(), o.width_px, t.width_px) &&
           !seenApart(t, o);
  });
}

// Each of two instruments has a detection in its gate that points its way and not the
// other's (the hands' shafts point apart), and one of the two lies where its track predicted:
// the detector sees the shafts apart, and the other tip moved on its own (a tool stopping
// short). Interlocked jaws split into two blobs whose ends each point their own way too, but
// neither end is at a predicted tip. Detectors without an axis never tell near tips apart.
bool ToolTracker::seenApart(const Track& a, const Track& b) const {
  // 0: none, 1: in the gate, 2: within the measurement noise of the prediction too.
  const auto ownDetection = [&](const Track& t, const Track& other) {
    int best = 0;
    for (const ToolCandidate& c : candidates_) {
      if (!pointsTheSameWay(t.shaft_dir, c.shaft_dir) ||
          pointsTheSameWay(other.shaft_dir, c.shaft_dir))
        continue;
      const cv::Point2d tip = tipFor(t, c), off = tip - t.kalman.position();
      if (t.kalman.mahalanobis2(tip) > params_.gate_chi2) continue;
      best = std::max(best,
                      off.dot(off) <= params_.gate_chi2 * t.kalman.measurementNoisePx2() ? 2 : 1);
    }
    return best;
  };
  const int da = ownDetection(a, b), db = ownDetection(b, a);
  return da > 0 && db > 0 && std::max(da, db) == 2;
}

// An instrument unseen for a while may have moved past its gate (a fast move, motion blur):
// a detection of its hand as sure as its last one (a weaker one, such as its shaft with the
// jaws hidden, is not) takes it over.
bool ToolTracker::staleFor(const Track& t, const ToolCandidate& c) const {
  return params_.reacquire_after_frames > 0 && t.misses >= params_.reacquire_after_frames &&
         couldTakeOver(t, c, 0.9 * t.seen_score);
}

// An instrument pulled back through its trocar slides along its own axis, fast, past the
// gate: a detection back along the axis of a track that lost its tip a moment ago is that
// instrument. (Without a known axis, or after a longer coast, a detection near a track is not
// taken as the instrument.)
bool ToolTracker::slidAlongAxis(const Track& t, const ToolCandidate& c) const {
  // Its jaws seen there are enough, however weak (jaws alone, their shaft already out of view,
  // score low); where only its shaft ends, the jaws may be hidden anywhere along the axis.
  const double min_score = c.tip_seen ? 0.0 : 0.9 * t.seen_score;
  // The same instrument points the same way (another one further along the axis does not).
  const bool same_way = pointsTheSameWay(t.shaft_dir, c.shaft_dir);
  // Pulled back, towards its trocar: pushed in, a tool moves as fast as the hand can aim it, and
  // a detection far ahead of it is more often a crossing shaft's end.
  const cv::Point2d moved = c.tip_px - t.kalman.position();
  const bool backwards = t.shaft_dir[0] * moved.x + t.shaft_dir[1] * moved.y > 0;
  return t.misses >= 1 && t.misses <= kJustLostFrames && couldTakeOver(t, c, min_score) &&
         onShaftAxis(t.shaft_dir, moved) && same_way && backwards;
}

// One blade of open jaws, its partner past the border, pointing off the axis its track had
// from its last detection of more than a blade (at most max_occluded_s ago): its end is not
// the tip, which lies on the axis, up to the opening away (see assign). Closed jaws seen as
// one blade point along the axis and are taken as they are. A blade already held stays held
// while it is too thin to be closed jaws, however close to that axis it turns: the axis is
// the one the instrument had when last seen whole, and the instrument turns too (the blade's
// end taken as the tip would be 15-22 px off). A blade is not first held by a track unseen for
// longer than kStaleAxisS: held where its prediction put it, a tip carried that long would
// stay there (22-27 px off).
bool ToolTracker::oneBladeOffAxis(const Track& t, const ToolCandidate& c) const {
  if (!t.held_before && t.unseen_s > kStaleAxisS) return false;
  return c.one_blade && !t.axis_from_blade && cv::norm(t.shaft_dir) > 0 &&
         (angleBetween(t.shaft_dir, c.shaft_dir) > kOneBladeOffAxisRad ||
          (t.held_before && c.thin_blade));
}

// Where a candidate puts a track's tip. One blade of open jaws (oneBladeOffAxis): in the first
// frame it is seen alone, where the jaw length says the tip lies (its pivot one jaw length back
// along the blade, the tip one jaw length from there along the track's axis; with no jaw length
// known, its end), which only decides whether it is this track's blade; after that, the offset from
// its end that the tip had then, turned by how much the blade has turned since (the jaws opening or
// closing). The blade's own direction is measured off its blob, a few degrees from its edge: only
// its change counts.
cv::Point2d ToolTracker::tipFor(const Track& t, const ToolCandidate& c) const {
  if (!oneBladeOffAxis(t, c)) return c.tip_px;
  const cv::Vec2d b = c.shaft_dir / cv::norm(c.shaft_dir);
  cv::Vec2d d;
  if (t.held_before)
    d = cv::Vec2d(t.blade_offset.x, t.blade_offset.y) + t.jaw_length_px * (b - t.blade_dir);
  else
    d = t.jaw_length_px * (b - t.shaft_dir / cv::norm(t.shaft_dir));
  return c.tip_px + cv::Point2d(d[0], d[1]);
}

// A track that started from one blade alone, left without a candidate, with a detection of the
// whole jaws or shaft near it: its tip and axis may have been that blade's (open jaws, the other
// blade past the border), and the detection sees more of the instrument.
bool ToolTracker::bladeOnlyBefore(const Track& t, const ToolCandidate& c) const {
  return t.active() && t.axis_from_blade && t.candidate < 0 && !c.one_blade && c.tip_seen &&
         (c.label.empty() || c.label == t.id) && !crossing(t) &&
         withinTwoWidths(t.kalman.position(), c.tip_px, t.width_px, c.width_px);
}

void ToolTracker::startTracks(cv::Size size) {
  std::vector<size_t> order(candidates_.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return candidates_[a].score > candidates_[b].score;
  });
  for (size_t ci : order) {
    if (assigned_[ci] >= 0) continue;
    const ToolCandidate& c = candidates_[ci];
    // A second detection of an instrument that already has a track is not a new instrument,
    // unless it may take that track over (slidAlongAxis, or labelled as that instrument and
    // staleFor: its label says whose tip it is, however near the lagging track it lies).
    // (One whose shaft points another way is another instrument, however near.)
    const bool duplicate = std::any_of(tracks_.begin(), tracks_.end(), [&](const Track& t) {
      const bool own_label_again = c.label == t.id && staleFor(t, c);
      return t.active() && !slidAlongAxis(t, c) && !carriedOntoOther(t, c) && !own_label_again &&
             !bladeOnlyBefore(t, c) && pointsTheSameWay(t.shaft_dir, c.shaft_dir) &&
             withinTwoWidths(t.kalman.position(), c.tip_px, t.width_px, c.width_px);
    });
    if (duplicate) continue;
    std::string wanted = c.label;
    if (wanted.empty() && std::abs(c.shaft_dir[0]) > 0.2)  // the trocar's side names the hand
      wanted = c.shaft_dir[0] < 0 ? "left" : "right";
    if (wanted.empty()) wanted = c.tip_px.x < size.width / 2.0 ? "left" : "right";
    Track* free = nullptr;
    for (Track& t : tracks_) {
      if (t.active() && !staleFor(t, c) && !slidAlongAxis(t, c) && !bladeOnlyBefore(t, c)) continue;
      if (t.id == wanted) free = &t;
      // One-tool setups (or unknown names) take any free track, unless the label says who.
      if (!free && c.label.empty() && tracks_.size() == 1) free = &t;
    }
    if (!free) continue;
    const bool taken_over = free->active();
    free->kalman = TipKalman(params_.kalman, px_per_mm_);
    free->kalman.init(c.tip_px);
    // A track taken over moved fast: it starts with the speed that took it there (which also
    // says whether its jaws are blurred, blurredAlongItsAxis).
    free->seen_velocity = {0, 0};
    if (taken_over && free->unseen_s > 0) {
      free->seen_velocity = (c.tip_px - free->seen_tip) * (1.0 / free->unseen_s);
      free->kalman.setVelocity(free->seen_velocity);
    }
    free->hits = 1;
    free->flow_slid = false;
    free->misses = 0;
    free->shaft_dir = c.shaft_dir;
    free->width_px = c.width_px;
    free->jaw_length_px = c.jaw_length_px;
    free->axis_from_blade = c.one_blade;
    free->confidence = c.score;
    free->seen_score = c.score;
    free->seen_tip = c.tip_px;
    free->unseen_s = 0;
    free->candidate = static_cast<int>(ci);
    free->status = params_.confirm_frames <= 1 || taken_over ? TrackStatus::kVisible
                                                             : TrackStatus::kTentative;
    assigned_[ci] = static_cast<int>(free - tracks_.data());
    for (Track& t : tracks_)
      if (&t != free && t.active() && carriedOntoOther(t, c)) t.lose();
  }
}

// A track carried by optical flow (undetected this frame) that sits on a detection labelled
// as another instrument has been carried onto that instrument (the flow followed whatever
// was behind the lost tip): the detection says whose tip is there. Detections taken by a
// track this frame (two tools crossing) never get here.
bool ToolTracker::carriedOntoOther(const Track& t, const ToolCandidate& c) const {
  return t.status == TrackStatus::kOccluded && t.candidate < 0 && !c.label.empty() &&
         c.label != t.id && withinTwoWidths(t.kalman.position(), c.tip_px, t.width_px, c.width_px);
}

// A detected tip is reported where it was detected: the detectors are sub-pixel on synth and
// the filter's lag behind a moving tool is worse than their noise (the filter still gates,
// predicts and carries undetected tips).
cv::Point2d ToolTracker::reportedTip(const Track& t) const {
  if (params_.report_detections && t.candidate >= 0)
    return t.held ? t.held_tip : candidates_[t.candidate].tip_px;
  return t.kalman.position();
}

// A carried tip whose filter no longer knows where it is (the flow could not see its motion, a
// fast tool coasting on its prediction) is kept but not reported; so is one carried at a speed
// where the image is smeared (a withdrawal through the trocar accelerates past any
// constant-velocity prediction, and the detector loses the blurred jaws).
bool ToolTracker::uncertain(const Track& t) const {
  const cv::Vec2d v = t.kalman.velocityPxS();
  if (params_.max_carried_speed_mm_s > 0 &&
      cv::norm(v) > params_.max_carried_speed_mm_s * px_per_mm_)
    return true;
  const cv::Matx44d& p = t.kalman.covariance();
  const double half_trace = (p(0, 0) + p(1, 1)) / 2;
  const double det = p(0, 0) * p(1, 1) - p(0, 1) * p(1, 0);
  const double largest = half_trace + std::sqrt(std::max(0.0, half_trace * half_trace - det));
  return params_.max_carried_sigma_px > 0 && std::sqrt(largest) > params_.max_carried_sigma_px;
}

// A tip held off one blade of its jaws (its first frame, the prediction; then the kept
// offset). Like a carried tip, it is not reported while the tool moves fast (uncertain): the
// blurred blade's end and direction drift (a withdrawal started with one blade in view, 27-32
// px off).
bool ToolTracker::heldOffOneBlade(const Track& t) const { return t.candidate >= 0 && t.held; }

// A track that has seen nothing of its instrument but one blade does not know where the tip
// is: the blade's end, if the jaws are closed; up to 2 L sin(opening / 2) from it, if they
// are open with the other blade past the border (wide-open jaws entering with their tip still
// outside can be hundreds of pixels from any tip in view). It is shown once
// the whole jaws or the shaft are seen (they take it over, bladeOnlyBefore).
bool ToolTracker::onlyOneBladeSeen(const Track& t) const { return t.axis_from_blade; }

// An undetected tip whose instrument was sliding in or out along its own axis when last seen
// (between its last two detections): the flow cannot see that motion on a uniform shaft (the
// aperture problem), and a hand pulling an instrument out accelerates past the prediction
// (the first frames of a withdrawal: 31-134 px off); or one the flow has seen slide that fast
// since (where it can: rings, a band, the jaws; a withdrawal that starts as the detection is
// lost: 34-72 px off).
bool ToolTracker::lostSlidingAlongItsAxis(const Track& t) const {
  return params_.max_carried_axial_speed_mm_s > 0 &&
         (axialSpeedPxS(t) > params_.max_carried_axial_speed_mm_s * px_per_mm_ || t.flow_slid);
}

// A detected tip whose instrument slides along its own axis fast (a withdrawal): its jaws blur
// along the axis, and the detection lags or leads them (above 25 px a frame: 2.8-17 px RMS,
// mostly 5-10, against 1.9-3.1 below 20; up to 29-31 px off).
bool ToolTracker::blurredAlongItsAxis(const Track& t) const {
  return params_.max_shown_axial_speed_mm_s > 0 && t.candidate >= 0 &&
         axialSpeedPxS(t) > params_.max_shown_axial_speed_mm_s * px_per_mm_;
}

// How fast the instrument moved along its own axis between its last two detections (0 with
// no axis).
double ToolTracker::axialSpeedPxS(const Track& t) const {
  return axialSpeed(t.shaft_dir, t.seen_velocity);
}

std::vector<ToolState> ToolTracker::states() const {
  std::vector<ToolState> out;
  for (const Track& t : tracks_) {
    ToolState s;
    s.id = t.id;
    s.tip_px = t.active() ? reportedTip(t) : t.last_tip;
    switch (t.status) {
      case TrackStatus::kVisible:
        s.visibility = t.candidate >= 0 ? ToolVisibility::kVisible : ToolVisibility::kOccluded;
        if (heldOffOneBlade(t) && (uncertain(t) || t.held_outside))
          s.visibility = ToolVisibility::kOutOfView;
        break;
      case TrackStatus::kOccluded:
        s.visibility = uncertain(t) || lostSlidingAlongItsAxis(t) ? ToolVisibility::kOutOfView
                                                                  : ToolVisibility::kOccluded;
        break;
      case TrackStatus::kTentative:
      case TrackStatus::kLost: s.visibility = ToolVisibility::kOutOfView; break;
    }
    if (t.active() && (onlyOneBladeSeen(t) || blurredAlongItsAxis(t)))
      s.visibility = ToolVisibility::kOutOfView;
    if (s.visibility != ToolVisibility::kOutOfView) {
      const cv::Vec2d v = t.kalman.velocityPxS();
      s.velocity_px_s = {v[0], v[1]};
      s.confidence = t.confidence;
    }
    out.push_back(s);
  }
  return out;
}

std::optional<ToolCandidate> ToolTracker::assignedCandidate(const std::string& tool) const {
  for (const Track& t : tracks_)
    if (t.id == tool && t.candidate >= 0 && t.status != TrackStatus::kTentative &&
        t.status != TrackStatus::kLost)
      return candidates_[t.candidate];
  return std::nullopt;
}

}  // namespace lapar
