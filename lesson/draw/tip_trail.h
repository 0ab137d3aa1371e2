#pragma once
// Tip markers and fading trails as DrawList items: a ring on each instrument's tip (solid when
// the tip is seen, dashed and fainter while it is carried through an occlusion, nothing when
// out of view) and the path of the last `trail_s` seconds behind it, more transparent the
// older it is, broken where the tip was not seen. Sizes follow the frame height (designed at
// 1080p), like the HUD's. Pure and GL-free.
//
// Expected usage:
//   TipTrail trail;                                   // TipTrailStyle{} : 2 s, left cyan, right amber
//   every frame: trail.add(scene.pts_us, scene.tools);
//                trail.append(scene.pts_us, frame_size, draw_list);
//
// It does NOT track anything (ToolTracker does) or smooth the tips it is given.

#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <vector>

#include "lesson/draw/draw_list.h"
#include "tracking/scene_state.h"

namespace lapar {

struct TipTrailStyle {
  double trail_s = 2.0;             // how much of the past is drawn
  float ring_radius_px = 14;        // at 1080p
  float line_width_px = 4;          // at 1080p
  float opacity = 1;                // e.g. fading with a lost anchor
  int fade_steps = 8;               // trail pieces of constant opacity, oldest faintest
  std::map<std::string, Color> colors{{"left", {0.2f, 0.85f, 1.0f, 1}},
                                      {"right", {1.0f, 0.7f, 0.15f, 1}}};
  Color other{0.9f, 0.9f, 0.9f, 1};  // tools with no colour of their own
};

class TipTrail {
 public:
  explicit TipTrail(TipTrailStyle style = {});

  // Records this frame's tips; samples older than the trail are dropped.
  void add(int64_t pts_us, const std::vector<ToolState>& tools);
  // Appends the trails, then the markers, as of now_us.
  void append(int64_t now_us, cv::Size frame, DrawList& out) const;

  const TipTrailStyle& style() const { return style_; }

 private:
  struct Sample {
    int64_t pts_us;
    cv::Point2f tip_px;
    bool seen;  // visible or occluded
  };
  struct Tool {
    std::deque<Sample> samples;
    ToolVisibility last = ToolVisibility::kOutOfView;
  };
  void appendTrail(const std::string& id, const Tool& tool, int64_t now_us, float scale,
                   DrawList& out) const;
  void appendMarker(const std::string& id, const Tool& tool, float scale, DrawList& out) const;
  Color colorOf(const std::string& id) const;

  TipTrailStyle style_;
  std::map<std::string, Tool> tools_;
  std::vector<std::string> order_;  // first-seen order: items come out in a stable order
};

}  // namespace lapar
