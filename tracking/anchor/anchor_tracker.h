#pragma once
// AnchorTracker: the interface every anchor tracker has (lapar's own and the baselines it is
// measured against), and the factory that makes one.
//
// Expected usage:
//   auto tracker = createAnchorTracker(TrackerMethod::kLapar);
//   tracker->addAnchor(spec, reference_image);         // pixels of the anchor's reference frame
//   while (auto frame = source->read())
//     for (const AnchorState& a : tracker->update(*frame)) ...  // one state per anchor
//
// update() must see the frames of one video in order. A tracker draws nothing (see debug() for
// what a debug layer may show) and never reports tracking without a model it has verified, or
// (lapar) one carried from a verified model by the camera's measured motion for a bounded time
// (LaparTrackerParams::carry_max_frames; confidence below 0.5, inliers 0).

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "media/frame.h"
#include "tracking/anchor/anchor_region.h"
#include "tracking/anchor/anchor_template.h"
#include "tracking/anchor/background_motion.h"
#include "tracking/anchor/frame_pyramid.h"
#include "tracking/scene_state.h"

namespace lapar {

// "No time yet" for a frame time in µs: an anchor not seen, or not tracked, so far.
inline constexpr int64_t kNever = std::numeric_limits<int64_t>::min();

enum class TrackerMethod {
  kLapar,   // shared pyramid, LK + forward-backward, robust fit, template registration, ORB
  kThesis,  // the 2014 thesis: one point, pyramidal LK with 5 levels, no model, no recovery
  kCsrt,    // OpenCV-contrib's CSRT on the region's bounding box
  kKcf,     // OpenCV-contrib's KCF on the region's bounding box
};

// "lapar" | "thesis" | "csrt" | "kcf" (UsageError otherwise).
TrackerMethod parseTrackerMethod(const std::string& name);
std::string toString(TrackerMethod method);

// What a debug layer may draw for one anchor, in the current frame's pixels.
struct AnchorDebug {
  std::string id;
  std::vector<cv::Point2f> region;    // the anchor's outline; empty when its place is unknown
  std::vector<cv::Point2f> features;  // features measured this frame
  std::vector<uchar> inlier;          // per feature: 1 when the model agreed with it
};

class AnchorTracker {
 public:
  virtual ~AnchorTracker() = default;
  virtual std::string name() const = 0;
  // Adds an anchor defined on `reference` (its reference frame: grey, BGR or BGRA pixels; it
  // may be a frame of this video or another image of the scene). Throws UsageError for a
  // duplicate id and lapar::Error for a region that cannot be tracked.
  virtual void addAnchor(const AnchorSpec& spec, const cv::Mat& reference) = 0;
  virtual void removeAnchor(const std::string& id) = 0;
  // Processes the next frame. `instrument_mask` (CV_8UC1, frame size, non-zero = instrument)
  // is optional; trackers that cannot use it ignore it. One state per anchor, in the order the
  // anchors were added, stamped by the frame's pts_us.
  virtual std::vector<AnchorState> update(const Frame& frame,
                                          const cv::Mat& instrument_mask = {}) = 0;
  virtual std::vector<AnchorDebug> debug() const = 0;
};

struct LaparTrackerParams {
  PyramidParams pyramid;              // shared per frame: 5 levels, borders for a 21 px window
  cv::Size flow_window{11, 11};       // frame-to-frame LK window
  double max_fb_px = 1.0;             // forward-backward disagreement allowed
  double flow_threshold_px = 2.0;     // inlier threshold of the frame-to-frame fit
  bool predict = true;                // start LK from a constant-velocity prediction
  double max_area_change = 1.35;      // per frame
  double min_inlier_fraction = 0.2;   // registration inliers / corners the frame shows
  double min_visible_fraction = 0.3;  // corners the frame shows / all corners
  double acquire_min_clear = 0.5;     // Registration::clear_fraction needed to (re)acquire
  // For this many frames after a loss, a registration that lands within local_search_px of
  // where the anchor should be needs only the tracking criterion (an instrument is still half
  // over it); anywhere else, and later, the stricter appearance criterion above.
  int local_search_frames = 15;
  double local_search_px = 12.0;
  int acquire_features = 1500;        // ORB keypoints per frame while an anchor is lost
  int first_acquire_features = 2500;  // ... while one has never been found
  int acquire_max_side_px = 1280;     // ORB runs on the first pyramid level at most this wide
  // The camera's motion measured on the whole picture (BackgroundMotion) predicts every anchor;
  // off, an anchor is predicted from its own constant velocity.
  bool background_prediction = true;
  // A followed anchor is first registered on the finest level from the background's prediction;
  // its own frame-to-frame flow is measured only when that registration fails. Off: the flow
  // is always measured first (about twice the cost per anchor).
  bool register_from_background = true;
  BackgroundMotionParams background;
  // Carrying: an anchor that cannot verify itself this frame (an instrument over it, blur, part
  // of it out of view) is still reported where the background motion takes it, for at most
  // carry_max_frames in view since it was last verified (frames out of the picture, where it is
  // not reported, do not count), while its point is in the picture or within carry_border_px
  // of it (a prediction made while the anchor was away has drifted about that much), and the
  // anchors verified on this frame and the one before mostly moved as the background did (their
  // points within carry_agreement_px). 0 turns carrying off.
  int carry_max_frames = 30;
  // A carried frame on which the reference still looks as it should at the carried place
  // (Registration::clear_fraction >= acquire_min_clear there: its features could not be
  // followed, through glare or over-exposure, but its picture matches) does not count towards
  // carry_max_frames. An instrument over the anchor fails the match, so the limit holds there.
  bool carry_by_appearance = true;
  double carry_border_px = 16.0;
  double carry_agreement_px = 4.0;
  TemplateParams templ;
};

std::unique_ptr<AnchorTracker> createAnchorTracker(TrackerMethod method,
                                                   const LaparTrackerParams& params = {});

}  // namespace lapar
