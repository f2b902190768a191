// config/gesture_tracking.yaml: segmentation, skeleton, tracking and gesture parameters, and per
// outer camera the region in front of its door where people count.
#pragma once

#include <map>
#include <string>

#include "gesture_tracking/gesture_machine.h"
#include "gesture_tracking/people_tracker.h"

namespace gesture_tracking
{

struct GestureTrackingConfig
{
  TrackerConfig tracker;  ///< segmentation.region_* is the default; see cameras
  GestureConfig gestures;
  /// Per camera: the tracker's configuration with that camera's region.
  std::map<std::string, TrackerConfig> cameras;
  /// The configuration of `camera`; throws std::invalid_argument naming it when it has none.
  const TrackerConfig& forCamera(const std::string& camera) const;
};

/// Parses the YAML text; throws std::invalid_argument naming the key that is unknown, of the
/// wrong type or out of range.
GestureTrackingConfig parseGestureTrackingConfig(const std::string& yaml_text);

}  // namespace gesture_tracking
