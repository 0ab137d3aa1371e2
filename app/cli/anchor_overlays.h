#pragma once
// AnchorOverlays: the anchor part of `lapar render` without a lesson:
//   --anchor x,y[,r]   an anchor on the first frame (repeatable; r defaults to 40 px)
//   --attach           pin --overlay to the first anchor instead of the screen
//   --anchor-debug     draw the anchors' regions, features and inliers
//   --anchor-method M  lapar (default), thesis, csrt or kcf
//
// Expected usage in a render command:
//   AnchorOverlayOptions anchor_options;            // in the command's arguments
//   addAnchorOverlayOptions(cmd, anchor_options);
//   ...
//   AnchorOverlays anchors(anchor_options, overlay_path, at_text, {in.width, in.height});
//   for each frame (pts_us relative to the output's start):
//     DrawList extra = anchors.items(frame);         // tracks, then places
//     list.items.insert(list.items.end(), extra.items.begin(), extra.items.end());
//
// With --attach the overlay is placed (--at x,y,w,h, or centred on the anchor at 30 % of the
// frame's width) in the first frame's pixels, follows the anchor with its homography and fades
// out within 200 ms when the anchor is lost. It tracks on the frame's Y plane or its image;
// it does not draw and does not decode anything but the overlay clip.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "lesson/draw/draw_list.h"
#include "lesson/player/anchored_overlay.h"
#include "media/frame.h"
#include "tracking/anchor/anchor_tracker.h"

namespace CLI {
class App;
}

namespace lapar {

class OverlayClip;

struct AnchorOverlayOptions {
  std::vector<std::string> anchors;  // "x,y[,r]", first frame's pixels
  bool attach = false;
  bool debug = false;
  std::string method = "lapar";
};

void addAnchorOverlayOptions(CLI::App* cmd, AnchorOverlayOptions& options);

class AnchorOverlays {
 public:
  // Throws UsageError for a bad --anchor, --attach without --anchor or without an overlay.
  AnchorOverlays(const AnchorOverlayOptions& options, const std::string& overlay_path,
                 const std::string& at, cv::Size frame_size);
  ~AnchorOverlays();

  bool enabled() const { return !specs_.empty(); }
  // True when the overlay belongs to the anchor (the screen-fixed picture-in-picture must then
  // not be drawn as well).
  bool attached() const { return attached_ != nullptr; }
  // Tracks `frame` (the first call's frame is the anchors' reference) and returns what to draw
  // over it, stamped with its pts_us.
  DrawList items(const Frame& frame);
  const std::vector<AnchorState>& states() const { return states_; }

 private:
  void start(const Frame& frame);

  AnchorOverlayOptions options_;
  cv::Size frame_size_;
  std::vector<AnchorSpec> specs_;
  std::unique_ptr<AnchorTracker> tracker_;
  std::unique_ptr<OverlayClip> clip_;
  std::unique_ptr<AnchoredOverlay> attached_;
  std::vector<AnchorState> states_;
};

// "x,y[,r]" -> a point anchor; UsageError naming --anchor otherwise.
AnchorSpec parseAnchorOption(const std::string& text, int index);

}  // namespace lapar
