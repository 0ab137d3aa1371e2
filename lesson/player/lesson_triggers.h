#pragma once
// The advance triggers of one step, checked every frame: key, time, a tip in a target (held
// for hold_s), a live metric reaching a value, every instrument out of view (for hold_s).
// Holding is measured on the lesson clock from the first frame the condition held, and a break
// restarts it. Instruments missing from the SceneState count as out of view and not in any
// target: nothing fires on what was not seen.
//
// Expected usage: one StepTriggers per step entered; check() each unpaused frame.
// Does NOT change steps (the LessonPlayer does).

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "lesson/format/lesson.h"
#include "tracking/motion/motion_analyzer.h"
#include "tracking/scene_state.h"

namespace lapar {

struct TriggerContext {
  const Lesson& lesson;
  const SceneState& scene;
  const LiveMetrics& live;
  const std::vector<std::string>& keys;  // pressed since the last frame
  double step_s = 0;                     // lesson clock since the step began
  cv::Size frame;
};

class StepTriggers {
 public:
  explicit StepTriggers(const LessonStep& step);
  // What fired ("key space", "time 60 s", "tip right in target mark for 1 s", ...), if any.
  std::optional<std::string> check(const TriggerContext& context);

 private:
  bool holds(size_t i, bool condition, double hold_s, double step_s);
  const LessonStep* step_;
  std::vector<std::optional<double>> since_s_;  // per trigger: when its condition began
};

// A live metric as a trigger names it (tool: an id, "dominant", "non_dominant", "average";
// the metric "bimanual_dexterity" takes none). nullopt when it is not known yet.
std::optional<double> liveMetricValue(const MetricTrigger& trigger, const Lesson& lesson,
                                      const LiveMetrics& live);

// True when no instrument of the lesson (or, without any, of the scene) is in view.
bool allOutOfView(const Lesson& lesson, const SceneState& scene);

}  // namespace lapar
