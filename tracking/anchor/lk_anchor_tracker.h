#pragma once
// LkAnchorTracker: lapar's anchor tracker (TrackerMethod::kLapar).
//
// Per frame: one pyramid shared by every anchor. Each tracked anchor is registered against its
// reference template from where the camera's motion puts it (on the finest level: a correction
// of a pixel or two); only when that fails are its corner features followed from the previous
// frame with pyramidal LK and a forward-backward check, a robust fit of the anchor's model
// (reference -> frame) passing the geometry checks, and registered from there. Registration
// corrects drift and confirms the region still looks like itself. Only a confirmed model is
// reported as tracking (or a carried one, below); anything else is "lost", and a lost anchor is
// looked for every frame: where the camera's motion has carried it, where it was, then
// anywhere with ORB, each candidate verified by registration.
//
// The camera's motion over the whole picture (BackgroundMotion) predicts every anchor, and
// carries one that cannot verify itself for a bounded time (see LaparTrackerParams).
//
// Anchors whose reference image has the frame's size are first tried in place, so an anchor
// marked on frame 0 of a video is found at once; on another video ORB finds it.
//
// Not thread-safe; one instance per video stream.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tracking/anchor/anchor_acquisition.h"
#include "tracking/anchor/anchor_template.h"
#include "tracking/anchor/anchor_tracker.h"
#include "tracking/anchor/frame_pyramid.h"

namespace lapar {

class LkAnchorTracker final : public AnchorTracker {
 public:
  explicit LkAnchorTracker(const LaparTrackerParams& params = {});
  ~LkAnchorTracker() override;

  std::string name() const override { return "lapar"; }
  void addAnchor(const AnchorSpec& spec, const cv::Mat& reference) override;
  void removeAnchor(const std::string& id) override;
  std::vector<AnchorState> update(const Frame& frame,
                                  const cv::Mat& instrument_mask = {}) override;
  std::vector<AnchorDebug> debug() const override;

 private:
  struct Track;
  bool follow(Track& track, const cv::Mat& mask);
  bool acquire(Track& track, const cv::Mat& mask);
  std::optional<cv::Matx33d> cameraMotion() const;
  std::optional<cv::Matx33d> flowGuess(Track& track, const cv::Mat& mask);
  bool acceptable(const Track& track, const Registration& reg, bool acquiring) const;
  bool backgroundAgrees() const;
  bool mayCarry(const Track& track) const;
  bool pointInView(const cv::Matx33d& h, const Track& track, double margin_px) const;
  void carry(Track& track);
  cv::Matx33d predictedPose(const Track& track) const;
  void adopt(Track& track, const Registration& reg, bool continuing);
  void recordFailure(Track& track);
  AnchorState stateOf(const Track& track) const;
  const FrameKeypoints& frameKeypoints(bool thorough);

  LaparTrackerParams params_;
  std::vector<std::unique_ptr<Track>> tracks_;
  FramePyramid previous_, current_;
  bool have_previous_ = false;
  std::optional<FrameKeypoints> keypoints_;  // of current_, computed when first needed
  BackgroundMotion background_;
  std::optional<BackgroundStep> motion_;  // previous_ -> current_, when the picture agrees on one
};

}  // namespace lapar
