#include "tracking/scene_state.h"

namespace lapar {

std::string toString(AnchorStatus status) {
  switch (status) {
    case AnchorStatus::kAcquiring: return "acquiring";
    case AnchorStatus::kTracking: return "tracking";
    case AnchorStatus::kLost: return "lost";
    case AnchorStatus::kReacquired: return "reacquired";
  }
  return "unknown";
}

std::string toString(ToolVisibility visibility) {
  switch (visibility) {
    case ToolVisibility::kVisible: return "visible";
    case ToolVisibility::kOccluded: return "occluded";
    case ToolVisibility::kOutOfView: return "out_of_view";
  }
  return "unknown";
}

}  // namespace lapar
