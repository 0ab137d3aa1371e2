#pragma once
// The tip detector a lesson's instruments ask for, with their settings applied (lesson.h's
// MarkerDetectorSettings, ShaftDetectorSettings, ModelDetectorSettings), for the LessonSession.
//
// Expected usage:
//   ToolTracker tools(lessonToolDetector(lesson, reference.size()));
//
// The first instrument that names a detector picks its type (shaft geometry when none does);
// with markers, every marker instrument adds its colour, named by its hand ("left" / "right").
// Lengths in the lesson are reference-frame pixels and become fractions of its diagonal. It
// does NOT check the settings (the lesson parser does).

#include <memory>

#include <opencv2/core/types.hpp>

#include "lesson/format/lesson.h"
#include "tracking/tools/marker_detector.h"
#include "tracking/tools/shaft_detector.h"
#include "tracking/tools/tool_detector.h"

namespace lapar {

MarkerDetectorParams markerParamsOf(const Lesson& lesson);
// One calibrated colour (lapar calibrate marker's, OpenCV units) in a lesson's units.
MarkerDetectorSettings lessonMarkerSettings(const MarkerColour& colour);
ShaftDetectorParams shaftParamsOf(const ShaftDetectorSettings& settings, cv::Size reference);
// The settings that pick the detector: the first instrument's that names one (nullptr: none
// does, shaft geometry with its defaults).
const DetectorSettings* lessonDetectorSettings(const Lesson& lesson);
std::unique_ptr<ToolDetector> lessonToolDetector(const Lesson& lesson, cv::Size reference);

}  // namespace lapar
