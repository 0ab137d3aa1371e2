#pragma once
// ToolTracker: turns per-frame tip candidates into one stable track per instrument ("left",
// "right"), every frame, as SceneState's ToolState list.
//
//   - a constant-velocity Kalman filter per instrument (TipKalman, thesis ch. V noise);
//   - gated association: squared Mahalanobis distance of each candidate from each track's
//     prediction (chi-square gate), plus a penalty for a different shaft direction, solved
//     jointly for all tracks, so two tips that cross keep their identities; while two tips
//     are closer than two shaft widths, only candidates within the measurement noise count
//     (the rest are the merged shafts' ends), unless the detector still sees the two apart
//     (a detection pointing each one's way, one of them where its track predicted);
//   - a track left without a candidate asks the detector to look again inside its gate at the
//     detector's lower bar (ToolDetector::redetect; the trained detector has one);
//   - a detected tip is reported where it was detected (the filter gates, predicts, carries),
//     except one blade of open jaws whose partner is past the border (ToolCandidate::one_blade)
//     pointing off the track's axis: gated where the jaw length puts the tip, which then keeps
//     the offset from that blade's end it had when the blade was first seen alone, turned as
//     the blade turns (the jaws opening or closing), and held so while the blade is too thin
//     to be closed jaws (ToolCandidate::thin_blade) however close to that axis it turns; a
//     track unseen for a quarter of a second does not start holding a blade (its axis is
//     stale); a blade does not turn an axis the track had from more than a blade, and a tip
//     placed from a blade is not reported while the tool moves as fast as
//     max_carried_speed_mm_s, nor where it lies outside the picture (the jaws leaving it); a track
//     that has seen nothing of its instrument but one blade is not reported at all (its tip is not
//     known);
//   - a tip that is not detected is carried by pyramidal Lucas-Kanade flow on the instrument
//     near its last tip (FramePyramid, on the frame halved to at most flow_width_px; trusted
//     across the shaft's axis only) for up to max_occluded_s (state "occluded"), and not
//     reported while the filter is unsure of it (max_carried_sigma_px), it moves faster than
//     max_carried_speed_mm_s, or its instrument was sliding along its axis faster than
//     max_carried_axial_speed_mm_s when last seen (the flow cannot see that on a plain shaft)
//     or the flow saw it slide that fast since (it can on rings or a band: a withdrawal the
//     prediction lags), then declared out of view; one whose prediction leaves the frame (or enters
//     its letterbox bars) is out of view at once; a detected tip whose instrument slides along its
//     axis faster than max_shown_axial_speed_mm_s is not reported (the jaws blur; withdrawals);
//   - new tracks take the hand their shaft comes from (the trocar side), or the marker's
//     label, and become visible after confirm_frames consecutive detections; a track unseen
//     for a while, or one that just lost its tip and has its jaws detected back along its own
//     axis past the gate (a fast withdrawal), is taken over by that detection; so is one
//     left behind by a detection labelled as its instrument, however near it lies; so is one
//     started from a lone blade, by the whole jaws or shaft seen near it.
//     A carried track sitting on a detection labelled as another instrument has followed that
//     instrument: it is dropped, and the detection starts its own track.
//
// Expected usage:
//   ToolTracker tracker(createToolDetector("shaft"));
//   while (auto frame = source->read()) scene.tools = tracker.update(*frame);
//
// It does NOT triangulate (StereoTipLocator does) or draw anything.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "media/frame.h"
#include "tracking/anchor/frame_pyramid.h"
#include "tracking/scene_state.h"
#include "tracking/tools/tip_kalman.h"
#include "tracking/tools/tool_detector.h"

namespace lapar {

struct ToolTrackerParams {
  // Track ids; replaced by the detector's own tools() when it names them.
  std::vector<std::string> tools{"left", "right"};
  TipKalmanParams kalman;
  double px_per_mm = 0;             // image scale for Q and R; 0: frame width / view_width_mm
  double view_width_mm = 120;       // nominal width of the view at working distance
  double gate_chi2 = 13.8;          // 99.9 % of a 2-dof chi-square
  double min_score = 0.15;          // weaker candidates are ignored
  double min_gated_score = 0.02;    // a re-search inside a track's gate (ToolDetector::redetect)
                                    // accepts candidates down to this score
  double direction_weight = 8.0;    // chi-square units per radian² of shaft-direction change
  int confirm_frames = 2;           // consecutive detections before a new track is shown
  double max_occluded_s = 1.0;      // how long an undetected tip is carried before it is lost
  int reacquire_after_frames = 2;   // an occluded track unseen this long is taken over by a new
                                    // detection of its hand outside its gate (0: never)
  double flow_r_scale = 0.25;       // optical-flow measurement noise, relative to R (it is
                                    // sub-pixel on the shaft's edges)
  bool optical_flow = true;
  int flow_width_px = 640;          // the flow runs on the frame halved until at most this wide
                                    // (0: at full size)
  double max_carried_sigma_px = 8;  // a carried tip less sure than this is not reported
  double max_carried_speed_mm_s = 100;  // nor one carried faster than this (0: any speed)
  double max_carried_axial_speed_mm_s = 70;  // nor one whose instrument was sliding along its
                                             // axis this fast when last seen (0: any speed)
  // A detected tip whose instrument slides along its own axis faster than this between its
  // last two detections is not reported either: its jaws blur along the axis (0: any speed).
  double max_shown_axial_speed_mm_s = 105;
  bool report_detections = true;    // a detected tip is reported as detected, not filtered
  double out_of_view_margin_px = 2; // a prediction this far outside the frame has left it
};

class ToolTracker {
 public:
  explicit ToolTracker(std::unique_ptr<ToolDetector> detector, ToolTrackerParams params = {});
  ~ToolTracker();

  // One state per configured tool, in params.tools order, stamped with the frame's time.
  std::vector<ToolState> update(const Frame& frame);
  std::vector<ToolState> update(const cv::Mat& bgr, int64_t pts_us);

  // This frame's candidates (after the score filter), for debugging and evaluation.
  const std::vector<ToolCandidate>& candidates() const { return candidates_; }
  // The candidate each tool was given this frame (nullopt: none).
  std::optional<ToolCandidate> assignedCandidate(const std::string& tool) const;
  const ToolDetector& detector() const { return *detector_; }
  const ToolTrackerParams& params() const { return params_; }

 private:
  struct Track;
  void predictAll(double dt_s);
  void associate(cv::Size frame_size);
  void assign(int track, int candidate, bool second_look);
  void researchGates(const cv::Mat& bgr);
  void carryUnseen(const cv::Mat& bgr, const cv::Mat& grey, double dt_s);
  cv::Mat flowGrey(const cv::Mat& bgr);
  std::optional<cv::Point2d> flowMotion(const Track& t);
  cv::Matx22d flowNoise(const Track& t) const;
  void startTracks(cv::Size frame_size);
  bool outsidePicture(const cv::Mat& bgr, const cv::Point2d& p);
  bool couldTakeOver(const Track& t, const ToolCandidate& c, double min_score) const;
  bool crossing(const Track& t) const;
  bool seenApart(const Track& a, const Track& b) const;
  bool staleFor(const Track& t, const ToolCandidate& c) const;
  bool slidAlongAxis(const Track& t, const ToolCandidate& c) const;
  bool carriedOntoOther(const Track& t, const ToolCandidate& c) const;
  bool oneBladeOffAxis(const Track& t, const ToolCandidate& c) const;
  cv::Point2d tipFor(const Track& t, const ToolCandidate& c) const;
  bool bladeOnlyBefore(const Track& t, const ToolCandidate& c) const;
  std::vector<ToolState> states() const;
  cv::Point2d reportedTip(const Track& t) const;
  bool uncertain(const Track& t) const;
  bool heldOffOneBlade(const Track& t) const;
  bool onlyOneBladeSeen(const Track& t) const;
  double axialSpeedPxS(const Track& t) const;
  bool lostSlidingAlongItsAxis(const Track& t) const;
  bool blurredAlongItsAxis(const Track& t) const;

  std::unique_ptr<ToolDetector> detector_;
  ToolTrackerParams params_;
  std::vector<Track> tracks_;
  std::vector<ToolCandidate> candidates_;
  std::vector<int> assigned_;  // per candidate: track index or -1
  std::optional<cv::Rect> picture_;  // this frame's, once asked for (outsidePicture)
  cv::Mat previous_grey_;      // the last frame, as flowGrey made it
  FramePyramid previous_pyramid_, pyramid_;
  double flow_scale_ = 1;  // flowGrey's width over the frame's
  int64_t frame_count_ = 0;
  int64_t last_pts_us_ = -1;
  double px_per_mm_ = 0;
};

}  // namespace lapar
