#pragma once
// Millimetres for tips that one camera sees: the camera's calibration and the apparent width
// of something of known width (a marker band, or a shaft's diameter) give each detected tip's
// depth (TipLocator's monocular fallback). `lapar track --calibration` and lessons played or
// rendered with `--calibration` use it.
//
// Expected usage:
//   TipLocator::Settings widths = monoDepthSettings(marker_width_mm, tracker.detector());
//   if (!knowsAWidth(widths)) throw UsageError(...);  // the caller says where to give one
//   const CameraIntrinsics camera = cameraForFrames(calibration, frame_size);
//   StereoTips mm = monoTipDepth(camera, widths, view_size);
//   mm.locate(states, tracker, view_bgr, {});          // states in the view's pixels
//
// Tips carried without a detection have no width, so no millimetres.

#include <map>
#include <memory>
#include <opencv2/core/types.hpp>
#include <string>

#include "tracking/stereo/stereo.h"
#include "tracking/stereo/stereo_tips.h"
#include "tracking/tools/tool_detector.h"

namespace lapar {

// The band widths a marker detector holds (a marker file's or a lesson's width_mm), per
// instrument; none for other detectors.
std::map<std::string, double> markerWidthsMm(const ToolDetector& detector);
// One width for every instrument when marker_width_mm > 0 (--marker-width-mm), else each
// instrument's own from the detector.
TipLocator::Settings monoDepthSettings(double marker_width_mm, const ToolDetector& detector);
bool knowsAWidth(const TipLocator::Settings& settings);
// The calibration's camera (a one-camera file, or a stereo file's left camera), checked to be
// for frames of `frame` size (a file that does not say is taken to be). Throws lapar::Error
// starting "--calibration FILE: " when the file is bad or for another size.
CameraIntrinsics cameraForFrames(const std::string& calibration, cv::Size frame);
// The monocular locator for tips found in `view` (the frames' size, or a tracking view's).
StereoTips monoTipDepth(const CameraIntrinsics& camera, TipLocator::Settings settings,
                        cv::Size view);
// The stereo locator: the pair's calibration (M1 D1 M2 D2 R T) rectified at the views' size,
// `right_detector` run on the right view, and `settings` for the monocular fallback. Throws
// lapar::Error starting "--calibration FILE: " (a missing key is named with its line).
StereoTips stereoTipDepth(const std::string& calibration, TipLocator::Settings settings,
                          cv::Size view, std::unique_ptr<ToolDetector> right_detector);

}  // namespace lapar
