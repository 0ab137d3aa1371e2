#pragma once
// The baselines lapar's anchors are measured against, behind the AnchorTracker interface:
//
// - ThesisPointTracker (TrackerMethod::kThesis): the 2014 thesis's method (ch. VI): one point
//   per anchor (the clicked point or the centroid), pyramidal Lucas–Kanade with 5 levels from
//   frame to frame, no motion model, no verification. The content moves by the point's shift.
//   Lost when LK loses the point; it has no way of finding it again.
// - OpenCvBoxTracker (kCsrt, kKcf): OpenCV-contrib's discriminative correlation filter
//   trackers on the region's bounding box. CSRT also estimates scale; neither rotates. Their
//   update() result decides tracking / lost.
//
// They use no instrument mask and report confidence 1 while tracking (they expose no score).

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "tracking/anchor/anchor_tracker.h"
#include "tracking/anchor/frame_pyramid.h"

namespace cv {
class Tracker;
}

namespace lapar {

class ThesisPointTracker final : public AnchorTracker {
 public:
  ThesisPointTracker();
  ~ThesisPointTracker() override;
  std::string name() const override { return "thesis"; }
  void addAnchor(const AnchorSpec& spec, const cv::Mat& reference) override;
  void removeAnchor(const std::string& id) override;
  std::vector<AnchorState> update(const Frame& frame, const cv::Mat& instrument_mask) override;
  std::vector<AnchorDebug> debug() const override;

 private:
  struct Point;
  std::vector<std::unique_ptr<Point>> points_;
  PyramidParams params_;
  FramePyramid previous_, current_;
  bool have_previous_ = false;
};

enum class BoxTrackerKind { kCsrt, kKcf };

class OpenCvBoxTracker final : public AnchorTracker {
 public:
  explicit OpenCvBoxTracker(BoxTrackerKind kind);
  ~OpenCvBoxTracker() override;
  std::string name() const override { return kind_ == BoxTrackerKind::kCsrt ? "csrt" : "kcf"; }
  void addAnchor(const AnchorSpec& spec, const cv::Mat& reference) override;
  void removeAnchor(const std::string& id) override;
  std::vector<AnchorState> update(const Frame& frame, const cv::Mat& instrument_mask) override;
  std::vector<AnchorDebug> debug() const override;

 private:
  struct Box;
  BoxTrackerKind kind_;
  std::vector<std::unique_ptr<Box>> boxes_;
};

}  // namespace lapar
