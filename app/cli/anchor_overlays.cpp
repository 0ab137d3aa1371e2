#include "app/cli/anchor_overlays.h"

#include <CLI/CLI.hpp>

#include <algorithm>

#include "app/cli/cli_util.h"
#include "app/session/overlay_clip.h"
#include "lesson/draw/anchor_debug_layer.h"
#include "lesson/format/anchor_file.h"
#include "media/error.h"
#include "media/message_text.h"
#include "tracking/anchor/frame_pyramid.h"

namespace lapar {
namespace {

std::array<cv::Point2d, 4> placement(const std::string& at, const AnchorSpec& anchor,
                                     cv::Size clip, cv::Size frame) {
  cv::Rect2d r;
  if (!at.empty()) {
    r = parseRect("--at", at);
  } else {
    r.width = std::max(2, frame.width * 3 / 10);
    r.height = std::max(2.0, clip.height * r.width / std::max(1, clip.width));
    r.x = anchor.region.point.x - r.width / 2;
    r.y = anchor.region.point.y - r.height / 2;
  }
  // Outer pixel edges, as pixelRectCorners.
  const double x0 = r.x - 0.5, y0 = r.y - 0.5;
  return {cv::Point2d(x0, y0), cv::Point2d(x0 + r.width, y0),
          cv::Point2d(x0 + r.width, y0 + r.height), cv::Point2d(x0, y0 + r.height)};
}

}  // namespace

void addAnchorOverlayOptions(CLI::App* cmd, AnchorOverlayOptions& options) {
  cmd->add_option("--anchor", options.anchors,
                  "An anchor on the first frame: x,y[,r] in pixels (radius default 40); "
                  "repeat for more");
  cmd->add_flag("--attach", options.attach,
                "Pin --overlay to the first --anchor: it follows the plate and fades out while "
                "the anchor is lost (--at places it on the first frame)");
  cmd->add_flag("--anchor-debug", options.debug,
                "Draw the anchors' regions, features and inliers");
  cmd->add_option("--anchor-method", options.method,
                  "Anchor tracker: lapar (default), thesis, csrt or kcf");
}

AnchorSpec parseAnchorOption(const std::string& text, int index) {
  const std::vector<double> v = parseNumbers("--anchor", text, 2, 3);
  const double radius = v.size() == 3 ? v[2] : kDefaultAnchorRadiusPx;
  if (!(radius > 0)) throw UsageError("--anchor '" + text + "': the radius must be positive");
  AnchorSpec spec;
  spec.id = "anchor" + std::to_string(index);
  spec.region = pointRegion({v[0], v[1]}, radius);
  return spec;
}

AnchorOverlays::AnchorOverlays(const AnchorOverlayOptions& options,
                               const std::string& overlay_path, const std::string& at,
                               cv::Size frame_size)
    : options_(options), frame_size_(frame_size) {
  for (size_t i = 0; i < options.anchors.size(); ++i) {
    AnchorSpec spec = parseAnchorOption(options.anchors[i], static_cast<int>(i));
    if (!cv::Rect2d(-0.5, -0.5, frame_size.width, frame_size.height).contains(spec.region.point))
      throw UsageError("--anchor '" + options.anchors[i] + "': outside the " +
                       sizeText(frame_size) + " frame");
    specs_.push_back(std::move(spec));
  }
  parseTrackerMethod(options.method);  // a bad name fails now, not at the first frame
  if (!options.attach) return;
  if (specs_.empty()) throw UsageError("--attach needs an --anchor");
  if (overlay_path.empty()) throw UsageError("--attach needs an --overlay");
  clip_ = OverlayClip::open(overlay_path);
  attached_ = std::make_unique<AnchoredOverlay>(
      placement(at, specs_.front(), clip_->size(), frame_size));
}

AnchorOverlays::~AnchorOverlays() = default;

void AnchorOverlays::start(const Frame& frame) {
  tracker_ = createAnchorTracker(parseTrackerMethod(options_.method));
  const cv::Mat reference = greyImage(frame).clone();
  for (const auto& spec : specs_) tracker_->addAnchor(spec, reference);
}

DrawList AnchorOverlays::items(const Frame& frame) {
  DrawList list;
  list.pts_us = frame.pts_us;
  if (!enabled()) return list;
  if (!tracker_) start(frame);
  states_ = tracker_->update(frame);
  const float scale = std::max(1.0f, frame.height() / 720.0f);
  if (attached_) {
    if (auto quad = attached_->update(states_.front(), frame.pts_us, clip_->at(frame.pts_us))) {
      PolylineItem border;
      border.points.assign(quad->corners.begin(), quad->corners.end());
      border.closed = true;
      border.color = {1, 1, 1, 0.85f * quad->opacity};
      border.width_px = 1.5f * scale;
      list.items.emplace_back(std::move(*quad));
      list.items.emplace_back(std::move(border));
    }
  }
  if (options_.debug) {
    const std::vector<AnchorDebug> debug = tracker_->debug();
    for (size_t i = 0; i < debug.size() && i < states_.size(); ++i)
      for (auto& item : anchorDebugItems(debug[i], states_[i], scale, static_cast<int>(i)))
        list.items.push_back(std::move(item));
  }
  return list;
}

}  // namespace lapar
