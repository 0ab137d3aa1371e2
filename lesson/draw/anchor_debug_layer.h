#pragma once
// The anchors' debug layer: what a tracker saw this frame, as DrawList items in frame pixels.
// The region's outline coloured by status (green tracking, cyan re-acquired; nothing where the
// place is unknown), each feature as a small square (green when the model agreed with it,
// orange when not), and a label with the id, status and confidence.
//
// A pure function of the tracker's debug output; it draws nothing itself.

#include <vector>

#include "lesson/draw/draw_list.h"
#include "tracking/anchor/anchor_tracker.h"
#include "tracking/scene_state.h"

namespace lapar {

// `scale` sizes lines and markers (1 for 720p; the render command passes height / 720).
// `slot` stacks the labels of anchors whose place is unknown in the top-left corner.
std::vector<DrawItem> anchorDebugItems(const AnchorDebug& debug, const AnchorState& state,
                                       float scale = 1.0f, int slot = 0);

Color anchorStatusColor(AnchorStatus status);

}  // namespace lapar
