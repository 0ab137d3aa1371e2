#include "app/session/tip_depth.h"

#include "media/error.h"
#include "media/message_text.h"
#include "tracking/stereo/calibration.h"
#include "tracking/tools/marker_detector.h"

namespace lapar {
namespace {

// lapar::Error with the option and file in front, once.
[[noreturn]] void rethrowFor(const std::string& calibration, const Error& e) {
  const std::string m = e.what();
  throw Error(m.rfind("--calibration", 0) == 0 ? m : "--calibration " + calibration + ": " + m);
}

}  // namespace

std::map<std::string, double> markerWidthsMm(const ToolDetector& detector) {
  std::map<std::string, double> widths;
  if (const auto* m = dynamic_cast<const ColourMarkerDetector*>(&detector))
    for (const MarkerColour& c : m->params().markers)
      if (c.width_mm > 0) widths[c.tool] = c.width_mm;
  return widths;
}

TipLocator::Settings monoDepthSettings(double marker_width_mm, const ToolDetector& detector) {
  TipLocator::Settings settings;
  settings.marker_width_mm = marker_width_mm;
  if (marker_width_mm <= 0) settings.marker_width_mm_by_tool = markerWidthsMm(detector);
  return settings;
}

bool knowsAWidth(const TipLocator::Settings& settings) {
  return settings.marker_width_mm > 0 || !settings.marker_width_mm_by_tool.empty();
}

CameraIntrinsics cameraForFrames(const std::string& calibration, cv::Size frame) {
  const std::string where = "--calibration " + calibration + ": ";
  CameraIntrinsics camera;
  try {
    camera = loadCameraCalibration(calibration);
  } catch (const Error& e) {
    rethrowFor(calibration, e);
  }
  const cv::Size calibrated(camera.width, camera.height);
  if (calibrated.width > 0 && calibrated != frame)
    throw Error(where + "the calibration is for " + sizeText(calibrated) +
                " images but the frames are " + sizeText(frame) +
                "; calibrate at the video's resolution");
  camera.width = frame.width;
  camera.height = frame.height;
  return camera;
}

StereoTips monoTipDepth(const CameraIntrinsics& camera, TipLocator::Settings settings,
                        cv::Size view) {
  const cv::Size own(camera.width, camera.height);
  const CameraIntrinsics seen = view == own ? camera : scaledIntrinsics(camera, view);
  return StereoTips(TipLocator(seen, std::move(settings)), nullptr);
}

StereoTips stereoTipDepth(const std::string& calibration, TipLocator::Settings settings,
                          cv::Size view, std::unique_ptr<ToolDetector> right_detector) {
  try {
    const StereoRig rig = loadStereoCalibration(calibration);
    return StereoTips(TipLocator(rig, view, std::move(settings)), std::move(right_detector));
  } catch (const UsageError&) {
    throw;
  } catch (const Error& e) {
    rethrowFor(calibration, e);
  }
}

}  // namespace lapar
