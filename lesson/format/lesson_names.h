#pragma once
// The names lesson.json gives each enum value, in the enums' order (lesson.h), shared by the
// parser and toString() so that the two cannot disagree. Internal to lesson/.

#include <string>
#include <vector>

namespace lapar::lesson_names {

inline const std::vector<std::string> kLevels = {"beginner", "intermediate", "advanced"};
inline const std::vector<std::string> kHands = {"left", "right"};
inline const std::vector<std::string> kDetectors = {"marker", "shaft", "model"};
inline const std::vector<std::string> kOverlayTypes = {"video", "image",     "outline", "text",
                                                       "hud",   "tip_trail", "target",  "model_3d"};
inline const std::vector<std::string> kShapes = {"polyline", "polygon", "circle", "arrow"};
inline const std::vector<std::string> kAnimations = {"none", "marching_dashes", "pulse"};
inline const std::vector<std::string> kAligns = {"left", "center", "right"};
inline const std::vector<std::string> kHudWidgets = {"clock", "path",       "speed",
                                                     "idle",  "smoothness", "out_of_view"};
inline const std::vector<std::string> kCorners = {"top_left", "top_right", "bottom_left",
                                                  "bottom_right"};
inline const std::vector<std::string> kTriggerTypes = {"key", "time", "tip_in_target", "metric",
                                                       "all_out_of_view"};
inline const std::vector<std::string> kScopes = {"step", "task"};
// Who a metric trigger watches, besides an instrument id.
inline const std::vector<std::string> kMetricSubjects = {"dominant", "non_dominant", "average"};

}  // namespace lapar::lesson_names
