#pragma once
// anchors.json: the anchors of `lapar track` (and of a lesson's "anchors" list), in pixels of
// their reference frame:
//
//   {"reference_frame": 0,
//    "anchors": [{"id": "a0", "point": [x, y], "radius": 40},
//                {"id": "a1", "rect": [x, y, w, h], "model": "similarity"},
//                {"id": "a2", "polygon": [[x, y], [x, y], [x, y]]}]}
//
// "model" is homography (default), similarity or translation; "radius" defaults to 40 px.
// Every error throws lapar::Error saying the file, the JSON path and what was expected, e.g.
// "anchors.json: /anchors/1/polygon: needs at least 3 points". Parsing does not know the
// frame size: checkAnchorsInFrame() checks the regions against it once the video is open.
//
// lesson.json's "anchors" (and its targets' regions) use the same keys and messages through
// parseAnchorSpec / parseAnchorRegion, which report every problem instead of throwing.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>
#include <opencv2/core/types.hpp>

#include "tracking/anchor/anchor_region.h"

namespace lapar {

constexpr double kDefaultAnchorRadiusPx = 40.0;

struct AnchorFile {
  std::string source;           // the file name, for messages
  int64_t reference_frame = 0;  // index of the frame the anchors were marked on
  std::vector<AnchorSpec> anchors;
};

AnchorFile readAnchorFile(const std::string& path);
AnchorFile parseAnchorJson(const std::string& text, const std::string& source);

// Throws when an anchor's point lies outside a frame of `size`, or less than half of its
// region does.
void checkAnchorsInFrame(const AnchorFile& file, cv::Size size);

// Receives one problem: where (a JSON Pointer such as "/anchors/1/polygon") and what was wrong.
using JsonProblemSink = std::function<void(const std::string& json_path, const std::string& what)>;

// The region of object `j` at `path`: "point" (+ "radius"), "rect" or "polygon". Other keys are
// the caller's to check. Reports each problem; nullopt when there was one.
std::optional<AnchorRegion> parseAnchorRegion(const nlohmann::json& j, const std::string& path,
                                              const JsonProblemSink& report);
// One anchor object: id, region and model. Reports every problem it finds (unknown keys, id,
// region, model); nullopt when there was any. Duplicate ids are the caller's to check.
std::optional<AnchorSpec> parseAnchorSpec(const nlohmann::json& j, const std::string& path,
                                          const JsonProblemSink& report);
// Why the anchor does not fit a reference frame of `size` ("" when it does), as
// checkAnchorsInFrame says it.
std::string anchorFrameProblem(const AnchorSpec& anchor, cv::Size size);

}  // namespace lapar
