#pragma once
// The recent path of each instrument's tip, kept from the SceneStates the player sees, and its
// drawing as a tip_trail overlay: a polyline over the last length_s that fades towards its
// tail, broken where the tip was out of view (occluded tips, carried by the tracker, count),
// and a ring at the tip. Frame pixels, scene clock.
// (The player's own small trail, until lesson/tip_trail.h's markers take over.)

#include <deque>
#include <map>
#include <string>

#include <opencv2/core/types.hpp>

#include "lesson/draw_list.h"
#include "lesson/lesson.h"
#include "tracking/scene_state.h"

namespace lapar {

class PlayerTrails {
 public:
  explicit PlayerTrails(double keep_s = 10.0) : keep_s_(keep_s) {}
  void add(const SceneState& scene);
  // Appends the trail of overlay.tool at scene time now_s; `scale` multiplies widths.
  void append(const TipTrailOverlay& overlay, double now_s, float opacity, float scale,
              DrawList& out) const;

 private:
  struct Point {
    double t_s;
    cv::Point2f p;
    bool seen;
  };
  double keep_s_;
  std::map<std::string, std::deque<Point>> tools_;
};

}  // namespace lapar
